"""Post-buckling of the balloon (Section 5.3): the paths of Figs. 9-13 from the model and the continuation.

Each case is the scene of the paper: t^d = 0.9, mu^e/mu^d = 10, V̄ = 0.3 and t^e = 0.9, 0.95, 1, loaded by
the pressure in compression (P̄ < 0) or in extension (P̄ > 0, t^e = 1).  A run is

1. the voltage ramp at P̄ = 0 (natural continuation in V̄ from the unloaded state),
2. pseudo-arclength continuation in P̄ (`reproduction.continuation`) with the two lowest eigenvalues of the
   tangent tracked at every point, saved as a `Branch` (CSV + states) that resumes if interrupted.

Branch switching, the paper's way (`imperfect_run`): before step 1 the mesh is moved by delta A times the
critical mode of the linear analysis, X -> X + delta A P_m(cos Theta) e_R (Theta the polar angle from the
north pole, the radial Legendre mode of the impedance method's critical m, uniform through the wall), with
delta A = +-1e-5 R_o.  Beyond the paper (`switch_run`): the perfect mesh is followed to the first zero
crossing of an eigenvalue, the crossing is located, and the continuation restarts along +-the SLEPc null
vector (`reproduction.branch_switching`).

The amplitude A of Section 5.3 is recorded unsigned by the model; a branch's `A_signed` column carries the sign
of delta A (or of the null vector), as in the paper's diagrams.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from mpi4py import MPI

from reproduction import branch_switching, continuation
from reproduction.branch import Branch
from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import Geometry, Material

PAPER_CASES = {
    # name: (t^e, side)
    "te0.9": (0.9, "compression"),
    "te0.95": (0.95, "compression"),
    "te1": (1.0, "compression"),
    "te1-extension": (1.0, "extension"),
}
TD, MU_RATIO, VOLTAGE, DELTA_A = 0.9, 10.0, 0.3, 1e-5


@dataclass(frozen=True)
class Case:
    """One post-buckling computation."""

    te: float
    side: str = "compression"
    td: float = TD
    mu_ratio: float = MU_RATIO
    V: float = VOLTAGE
    mesh: object = "coarse"
    kappa: float = 1e3
    P_range: tuple = (-1.2, 0.2)
    A_max: float = 0.3  # stop when the amplitude exceeds this
    lambda_i_min: float = 0.01  # stop before a point of the inner surface reaches the centre
    pole_gap_min: float = 0.02  # stop before the poles touch (no contact in the model)

    def __post_init__(self):
        if self.side not in ("compression", "extension"):
            raise InputError(f"side {self.side!r}: expected compression or extension")

    @property
    def geometry(self) -> Geometry:
        return Geometry(self.td, self.te)

    @property
    def material(self) -> Material:
        return Material(mu_ratio=self.mu_ratio)

    @property
    def direction(self) -> int:
        return -1 if self.side == "compression" else 1

    def to_dict(self) -> dict:
        return {"te": self.te, "td": self.td, "mu_ratio": self.mu_ratio, "V": self.V, "side": self.side,
                "mesh": str(self.mesh), "K": self.kappa, "P_range": list(self.P_range), "A_max": self.A_max}


def default_settings(case: Case, **changes) -> continuation.Settings:
    """Continuation settings used for the figures (arclength in the mean-displacement metric + P̄)."""
    base = dict(ds=0.01, ds_min=1e-6, ds_max=0.04, direction=case.direction, p_min=case.P_range[0],
                p_max=case.P_range[1], max_steps=400, predictor="secant", max_angle=0.3, eigen_floor=1e-2,
                locate_ds=2e-3)
    base.update(changes)
    return continuation.Settings(**base)


def critical_mode(case: Case) -> dict:
    """The critical mode m and threshold of the linear (impedance) analysis: {m, P, lambda_i}."""
    from reproduction import stability

    path = stability.loading_path(case.geometry, case.material, "P", case.V, case.side)
    point = stability.marginal(stability.critical_points(path, range(1, 21)), path)
    if point is None:
        raise InputError(f"no bifurcation of modes 1..20 on the {case.side} path of t^e = {case.te}")
    return {"m": point.m, "P": point.P, "lambda_i": point.lambda_i}


def legendre_imperfection(msh, m: int, amplitude: float) -> None:
    """Move the mesh nodes by amplitude P_m(cos Theta) e_R (the reference section S_0 becomes imperfect)."""
    x = msh.geometry.x
    R = np.hypot(x[:, 0], x[:, 1])
    cos_theta = np.where(R > 0, x[:, 1] / np.where(R > 0, R, 1.0), 1.0)
    Pm = np.polynomial.legendre.legval(cos_theta, [0.0] * m + [1.0])
    x[:, 0] += amplitude * Pm * x[:, 0] / R
    x[:, 1] += amplitude * Pm * x[:, 1] / R


def impedance_imperfection(msh, case: Case, critical: dict, amplitude: float) -> None:
    """Move the mesh nodes by amplitude times the impedance method's critical mode (`thresholds.mode_shape`):
    u = U_r(r) P_m(cos theta) e_r + U_theta(r)/M dP_m/dtheta e_theta, evaluated at the radius r(R) that each
    reference node has in the critical symmetric state (theta = Theta), normalised to max |u_r| = 1 on the
    outer surface and signed so that U_r(r_o) > 0 (the paper's perturbation, Section 5.2)."""
    from reproduction import radial, stability
    from reproduction import thresholds

    path = stability.loading_path(case.geometry, case.material, "P", case.V, case.side)
    shape = thresholds.mode_shape(path, critical["lambda_i"], critical["m"])
    state = radial.state_at_stretch(critical["lambda_i"], case.V, case.geometry, case.material)
    x = msh.geometry.x
    R = np.hypot(x[:, 0], x[:, 1])
    theta = np.arctan2(x[:, 0], x[:, 1])
    r = state.current_radius(R)
    in_de = R <= case.geometry.R_m + 1e-12 if case.geometry.has_de_layer else np.zeros(R.shape, bool)
    u_r, u_t = np.zeros_like(R), np.zeros_like(R)
    for layer, mask in (("de", in_de), ("elastic", ~in_de)):
        if layer in shape.r and mask.any():
            # one theta per node: displacement() tabulates radii x angles, so evaluate node by node on the
            # layer's own radial grid and interpolate in r
            _, ur_grid, ut_grid = shape.displacement(layer, theta[mask])
            cols = np.arange(mask.sum())
            grid = shape.r[layer]
            u_r[mask] = [np.interp(rk, grid, ur_grid[:, j]) for rk, j in zip(r[mask], cols)]
            u_t[mask] = [np.interp(rk, grid, ut_grid[:, j]) for rk, j in zip(r[mask], cols)]
    outer = np.isclose(R, case.geometry.R_o, atol=1e-9)
    scale = np.max(np.abs(u_r[outer])) if outer.any() else 1.0
    scale = msh.comm.allreduce(scale, op=MPI.MAX)
    sign = np.sign(shape.U_r["elastic" if "elastic" in shape.U_r else "de"][-1]) or 1.0
    u_r, u_t = sign * u_r / scale, sign * u_t / scale
    # e_r = (sin theta, cos theta), e_theta = (cos theta, -sin theta) in (X_1, X_2)
    x[:, 0] += amplitude * (u_r * np.sin(theta) + u_t * np.cos(theta))
    x[:, 1] += amplitude * (u_r * np.cos(theta) - u_t * np.sin(theta))


def field_imperfection(model, values: np.ndarray, amplitude: float) -> None:
    """Move the mesh nodes by amplitude times the displacement part of `values` (local W-values of the model,
    e.g. a SLEPc eigenvector), taken at the vertices (the geometry is affine: vertices are all it has)."""
    from scipy.spatial import cKDTree

    import dolfinx.fem as fem

    from reproduction.fem import compat

    w = fem.Function(model.W)
    w.x.array[: len(values)] = values
    w.x.scatter_forward()
    V1 = compat.function_space(model.msh, compat.vector_element(model.msh, 1))
    u1 = fem.Function(V1)
    u1.interpolate(w.sub(0).collapse() if model.has_potential else w)
    nodes = model.msh.geometry.x
    distance, index = cKDTree(V1.tabulate_dof_coordinates()[:, :2]).query(nodes[:, :2])
    if np.max(distance) > 1e-10:
        raise InputError("field_imperfection: mesh vertices and P1 dofs do not coincide")
    nodes[:, :2] += amplitude * u1.x.array.reshape(-1, 2)[index]


def build_problem(case: Case, imperfection=None, track: int = 2, comm=MPI.COMM_WORLD):
    """The model and its continuation problem in P̄; the mesh is perturbed first if `imperfection` is given:
    (m, delta A) for the radial Legendre mode, (values, delta A) for a field on the model's space, or
    (critical, delta A) with `critical` the dict of `critical_mode` for the impedance method's mode shape."""
    from reproduction.fem.continuation_problem import BalloonProblem
    from reproduction.fem.model import BalloonModel, ModelOptions

    model = BalloonModel(case.geometry, case.material, ModelOptions(kappa=case.kappa, mesh=case.mesh), comm)
    if imperfection is not None:
        shape, amplitude = imperfection
        if isinstance(shape, (int, np.integer)):
            legendre_imperfection(model.msh, int(shape), amplitude)
        elif isinstance(shape, dict):
            impedance_imperfection(model.msh, case, shape, amplitude)
        else:
            field_imperfection(model, shape, amplitude)
        model.refresh_reference()  # the surfaces and the cavity of the perturbed section
    return BalloonProblem(model, "P", track=track)


def critical_eigenvector(case: Case, critical: dict, cache: Path | None = None, quiet: bool = True) -> np.ndarray:
    """The critical mode on the finite-element mesh: the SLEPc eigenvector of mode m = critical["m"] of the
    tangent on the perfect fundamental branch at the impedance threshold lambda_i = critical["lambda_i"]
    (reached by pseudo-arclength in P̄, which passes the snap-through fold of the extension case).

    Normalised like `eigen.EigenSolver` (max |u_R| = 1 on the outer surface), signed so that its Legendre
    coefficient c_m > 0.  Cached as a .npy file (serial runs) when `cache` is given."""
    from reproduction.files import atomic_write

    if cache is not None and Path(cache).exists() and MPI.COMM_WORLD.size == 1:
        return np.load(cache)
    problem = build_problem(case, track=0)
    x0 = ramp_voltage(problem, case.V)
    lam_c, sign = critical["lambda_i"], case.direction
    settings = default_settings(case, ds_max=0.02)
    result = continuation.pseudo_arclength(problem, x0, 0.0, settings,
                                           stop=lambda pt: sign * (pt.data["lambda_bar"] - lam_c) >= 0,
                                           label=f"t^e={case.te} to the threshold", quiet=quiet)
    if result.status != "stopped":
        raise InputError(f"t^e = {case.te}: the fundamental branch did not reach lambda_i = {lam_c} ({result.status})")
    from reproduction.fem.eigen import EigenSolver

    x = result.branch.state(-1)
    problem.load(x, result.branch[-1].p)
    spectrum = EigenSolver(problem.model, nev=8).solve()
    pairs = [q for q in spectrum.pairs if q.mode == critical["m"]]
    if not pairs:
        raise InputError(f"t^e = {case.te}: no eigenvector of mode {critical['m']} among {spectrum.by_mode()}")
    pair = min(pairs, key=lambda q: abs(q.value))
    vector = pair.vector * np.sign(pair.legendre[critical["m"]])
    if cache is not None and MPI.COMM_WORLD.size == 1:
        def write(tmp):
            with open(tmp, "wb") as f:
                np.save(f, vector)
        atomic_write(Path(cache), write)
    return vector


def ramp_voltage(problem, V: float, quiet: bool = True) -> np.ndarray:
    """The state at P̄ = 0 under the voltage V̄ (natural continuation in V̄ from the unloaded state)."""
    if V == 0.0:
        return problem.state()
    pv = problem.with_parameter("V")
    pv.load(problem.state(), 0.0)
    s = continuation.Settings(ds=V / 3, ds_max=V, ds_min=V * 1e-4, direction=1)
    result = continuation.natural(pv, pv.state(), 0.0, V, s, label="voltage ramp", quiet=quiet)
    if result.status != "reached end":
        raise InputError(f"voltage ramp to V̄ = {V} stopped: {result.status}")
    x = result.branch.state(-1)
    problem.load(x, 0.0)
    return x


def _stop(case: Case):
    def stop(point) -> bool:
        d = point.data
        return (d.get("A", 0.0) > case.A_max or d.get("lambda_i_min", 1.0) < case.lambda_i_min
                or d.get("pole_gap", 1.0) < case.pole_gap_min)
    return stop


def _signed(branch: Branch, sign: float) -> None:
    for pt in branch.points:
        pt.data["A_signed"] = math.copysign(pt.data["A"], sign)


def run_branch(problem, x0, case: Case, settings: continuation.Settings, path=None, label="branch",
               sign: float = 1.0, parameters: dict | None = None, quiet: bool = False, **kw):
    """Pseudo-arclength in P̄ from (x0, P̄ = 0); the branch is saved at `path` (and resumed from it)."""
    rank, size = problem.model.comm.rank, problem.model.comm.size
    params = {"case": case.to_dict(), "settings": settings.to_dict(), "dofs": problem.model.n_dofs,
              **(parameters or {})}
    # resume only a branch of the same case, settings and imperfection (not the impedance values, which are
    # there for the record)
    branch = Branch.open(path, parameter="P", parameters=params, rank=rank, size=size,
                         match=("case", "settings", "dofs", "imperfection"))
    result = continuation.pseudo_arclength(problem, x0, 0.0, settings, branch=branch, stop=_stop(case),
                                           label=label, watch="A", quiet=quiet, **kw)
    _signed(result.branch, sign)
    result.branch.parameters.pop("end", None)  # of an earlier run of a resumed branch
    if result.status.startswith("step too small") and size == 1 and problem.track:
        # the path cannot be followed further: record what the tangent looks like there (docs/postbuckling.md)
        result.branch.parameters["end"] = instability_report(problem, result.branch.state(-1), result.branch[-1].p)
    if path is not None:
        result.branch.save_table()
    return result


def mode_key(case: Case) -> str:
    """A file name for the critical mode of a case: everything the mode depends on (not the stop criteria)."""
    key = f"te{case.te:g}-{case.side}-{case.mesh}"
    other = {"td": TD, "mu_ratio": MU_RATIO, "V": VOLTAGE, "kappa": 1e3}
    return key + "".join(f"-{k}{getattr(case, k):g}" for k, v in other.items() if getattr(case, k) != v)


def imperfect_run(case: Case, delta: float, path=None, settings=None, critical: dict | None = None,
                  mode: np.ndarray | str = "eigenvector", quiet=False):
    """The paper's way: the mesh perturbed by delta A times the critical mode, V̄ ramped, then P̄ followed.

    `mode`: "eigenvector" (the FE critical mode at the impedance threshold, `critical_eigenvector`),
    "impedance" (the impedance method's mode shape, `impedance_imperfection`), "legendre"
    (P_m(cos Theta) e_R), or an array of model values."""
    critical = critical or critical_mode(case)
    if isinstance(mode, str) and mode == "eigenvector":
        cache = None if path is None else Path(str(path)).with_name(f"mode-{mode_key(case)}.npy")
        mode = critical_eigenvector(case, critical, cache)
    shape = {"legendre": critical["m"], "impedance": critical}.get(mode, mode) if isinstance(mode, str) else mode
    problem = build_problem(case, (shape, delta))
    x0 = ramp_voltage(problem, case.V)
    settings = settings or default_settings(case)
    label = f"t^e={case.te} {case.side} dA={delta:+.0e}"
    kind = mode if isinstance(mode, str) else "eigenvector"
    return run_branch(problem, x0, case, settings, path, label, sign=delta,
                      parameters={"imperfection": {"m": critical["m"], "delta_A": delta, "shape": kind},
                                  "impedance": critical}, quiet=quiet), problem


def fundamental_run(case: Case, path=None, settings=None, quiet=False, max_bifurcations: int = 1):
    """The perfect mesh followed in P̄ until the first zero crossing that is not a fold of P̄."""
    problem = build_problem(case)
    x0 = ramp_voltage(problem, case.V)
    settings = settings or default_settings(case)
    stop_case = _stop(case)
    rank, size = problem.model.comm.rank, problem.model.comm.size
    branch = Branch.open(path, parameter="P", parameters={"case": case.to_dict(), "fundamental": True},
                         rank=rank, size=size)
    stop = lambda point: len(branch.events("bifurcation")) >= max_bifurcations or stop_case(point)
    result = continuation.pseudo_arclength(problem, x0, 0.0, settings, branch=branch, stop=stop,
                                           label=f"t^e={case.te} {case.side} fundamental", watch="lambda_bar",
                                           quiet=quiet)
    return result, problem


def symmetric_path(case: Case, lambda_max: float, quiet: bool = True) -> dict:
    """The perfect mesh followed in P̄ (through the snap-through fold) until lambda_bar > lambda_max:
    {"result", "bifurcations" (eigenvalue crossings that are not folds), "A_max", "lambda_max"}.  A path that
    stays radially symmetric has no bifurcation and A at the level of the mesh's own imperfection."""
    problem = build_problem(case)
    x0 = ramp_voltage(problem, case.V)
    result = continuation.pseudo_arclength(problem, x0, 0.0, default_settings(case),
                                           stop=lambda pt: pt.data["lambda_bar"] > lambda_max, quiet=quiet)
    if result.status != "stopped":
        raise ConvergenceError(f"t^e = {case.te}: the symmetric path stopped before lambda_i = {lambda_max} "
                               f"({result.status})")
    return {"result": result, "bifurcations": len(result.branch.events("bifurcation")),
            "A_max": float(np.nanmax(result.branch.column("A"))),
            "lambda_max": float(result.branch[-1].data["lambda_bar"])}


def switch_run(case: Case, fundamental, problem, paths=(None, None), settings=None, quiet=False):
    """Beyond the paper: locate the bifurcation flagged on the fundamental branch, then follow +-phi."""
    events = fundamental.branch.events("bifurcation")
    if not events:
        raise InputError(f"t^e = {case.te}: no eigenvalue crossing (other than a fold) on the fundamental branch")
    settings = settings or default_settings(case)
    index = fundamental.branch.points.index(events[0])
    critical = branch_switching.locate_crossing(problem, fundamental.branch, index, settings, tol=1e-7)
    spectrum = problem.spectrum(critical.x, critical.p)
    pair = min(spectrum.pairs, key=lambda q: abs(q.value))
    results = branch_switching.switch_at(problem, critical, replace(settings, direction=1), paths=paths,
                                         stop=_stop(case), quiet=quiet, watch="A", parameter="P",
                                         label=f"t^e={case.te} {case.side} switched",
                                         parameters={"case": case.to_dict(), "switch": {"m": pair.mode}})
    for sign, res in results.items():
        _signed(res.branch, sign)
        if res.branch.path is not None:
            res.branch.save_table()
    return {"P_c": critical.p, "m": pair.mode, "purity": pair.purity, "branches": results, "critical": critical}


# --- reading a branch: where it leaves the fundamental branch ---------------------------------------------
BIFURCATED_AMPLITUDE = 1e-3  # amplitude beyond which a point counts as bifurcated (a hundred times delta A)


def departure(result) -> float:
    """P̄ where the imperfect path leaves the fundamental branch: its limit point if it turns there (a fold at
    1e-3 < A < 0.02: subcritical side), else the first peak of the path's curvature (angle between successive
    tangents per unit arclength), where it bends onto the bifurcated branch.  (A fixed amplitude such as
    A = 1e-3 would not do: with the imperfection in the critical mode, A ~ delta A / (1 - P̄/P̄_c) reaches
    any multiple of delta A at a fixed fraction of P̄_c by construction.)"""
    for fold in result.branch.events("fold"):
        if 1e-3 < fold.data["A"] < 0.02:
            return fold.p
    kappa = result.branch.column("angle") / result.branch.column("ds")
    k = int(np.argmax(kappa > 5.0))
    if kappa[k] <= 5.0:
        raise ConvergenceError("the imperfect path never bends onto a bifurcated branch: no departure found")
    while k + 1 < len(kappa) and kappa[k + 1] > kappa[k]:
        k += 1
    return result.branch[k].p


def bifurcated(result):
    """(A, P) beyond the departure, sorted by A."""
    A, P = result.branch.column("A"), result.branch.column("P")
    keep = A > BIFURCATED_AMPLITUDE
    order = np.argsort(A[keep])
    return A[keep][order], P[keep][order]


# --- the two shapes of an even mode (Fig. 10) -------------------------------------------------------------
def even_mode_shapes(case: Case, critical: dict | None = None, vector: np.ndarray | None = None,
                     A_plus: float = 0.12, A_minus: float = 1.0, quiet: bool = True) -> dict:
    """Section 5.3 on t^e = 0.9: "in the former we observe the formation of a protrusion along the equatorial
    line; while in the latter the two poles collapse until we reach the self-contacting configuration".

    +delta A followed to A = A_plus: the polar angle (degrees) where the outer surface is furthest from the
    centre; -delta A followed to A = A_minus or until the inner poles are `case.pole_gap_min` apart (the model
    has no contact): the gap, A and P̄ where it stops, and its status."""
    critical = critical or critical_mode(case)
    if vector is None:
        vector = critical_eigenvector(case, critical)
    plus, problem = imperfect_run(replace(case, A_max=A_plus), DELTA_A, critical=critical, mode=vector, quiet=quiet)
    theta, r = problem.surface_radius(plus.branch.state(-1))
    minus, _ = imperfect_run(replace(case, A_max=A_minus), -DELTA_A, critical=critical, mode=vector, quiet=quiet)
    end = minus.branch[-1]
    return {"bulge_theta_deg": float(np.degrees(theta[int(np.argmax(r))])), "A_plus": plus.branch[-1].data["A"],
            "pole_gap": end.data["pole_gap"], "A_minus": end.data["A"], "P_minus": end.p, "status": minus.status}


# --- Koiter's law on the model: the zero-imperfection threshold -----------------------------------------------
LIMIT_POINT_A_MAX = 0.02  # the imperfect limit points lie at A < 0.01 for delta A <= 1e-4


def limit_point_study(case: Case, deltas, kind: str = "transcritical", critical: dict | None = None,
                      vector: np.ndarray | None = None, folder=None, quiet: bool = True) -> dict:
    """The limit point of the imperfect path for each imperfection amplitude in `deltas` (all of the sign on
    which the path turns), and Koiter's law fitted to them (`reproduction.imperfection.fit_limit_points`):
    {"delta", "P_fold", "fit", "critical"}.  fit.P_c is the threshold of the discrete model without
    imperfection, fit.eps the imperfection the perfect mesh already has in the critical mode."""
    from reproduction.imperfection import fit_limit_points

    critical = critical or critical_mode(case)
    if vector is None:
        vector = critical_eigenvector(case, critical)
    short = replace(case, A_max=LIMIT_POINT_A_MAX)
    folds = []
    for delta in deltas:
        path = None if folder is None else Path(folder) / f"te{case.te:g}-{case.side}-{case.mesh}-dA{delta:+.1e}"
        result, _ = imperfect_run(short, delta, path=path, critical=critical, mode=vector, quiet=quiet)
        turns = result.branch.events("fold")
        if not turns:
            raise ConvergenceError(f"t^e = {case.te}, delta A = {delta:g}: the path did not turn before "
                                   f"A = {short.A_max} ({result.status}); is this the side of the limit point?")
        folds.append(turns[0].p)
    return {"delta": list(deltas), "P_fold": folds, "fit": fit_limit_points(deltas, folds, kind),
            "critical": critical}


# --- why a branch stops -------------------------------------------------------------------------------------
LOCALISED = 0.1  # a mode is localised when fewer than this share of its surface's nodes carry a quarter of its peak


def instability_report(problem, x: np.ndarray, p: float) -> dict:
    """What the tangent looks like at (x, p), e.g. where a branch stopped: the lowest eigenvalue, the surface on
    which its eigenvector peaks ("inner" or "outer"), the polar angle of the peak (degrees from the north pole),
    the share of that surface's nodes carrying more than a quarter of the peak (a few nodes: a mode on the
    element scale, i.e. a surface instability that only the mesh resolves, such as the creasing of a strongly
    compressed face), and the smallest in-plane principal stretch of the wall with where it is (serial)."""
    from reproduction.fem.mesh import INNER, OUTER

    model = problem.model
    if model.comm.size != 1:
        raise InputError("instability_report runs on one process")
    spectrum = problem.spectrum(x, p)
    lowest = spectrum.pairs[0]
    peaks = {}
    for name, tag in (("inner", INNER), ("outer", OUTER)):
        coords, d1, d2 = model.surface_dofs(tag)
        size = np.hypot(lowest.vector[d1], lowest.vector[d2])
        peaks[name] = (size.max(), coords[int(np.argmax(size))], float(np.mean(size > 0.25 * size.max())))
    surface = max(peaks, key=lambda k: peaks[k][0])
    _, where, share = peaks[surface]
    cells = model.cell_stretches()  # the model holds (x, p) since problem.spectrum
    k = int(np.argmin(cells["in_plane_min"]))
    X = cells["X"][k]
    return {"eigenvalue": lowest.value, "n_unstable": spectrum.n_unstable, "surface": surface,
            "theta_deg": float(np.degrees(np.arctan2(where[0], where[1]))), "share": share,
            "localised": share < LOCALISED, "min_stretch": float(cells["in_plane_min"][k]),
            "min_stretch_R": float(np.hypot(*X)), "min_stretch_theta_deg": float(np.degrees(np.arctan2(*X))),
            "hoop_there": float(cells["hoop"][k])}


def deformed_section(problem, x: np.ndarray) -> dict:
    """The section at state x for plotting (serial): reference nodes X (n, 2), displacement u (n, 2) at the
    vertices, triangles (k, 3) and the layer tag of each triangle (mesh.DE or mesh.ELASTIC)."""
    import dolfinx.fem as fem

    from reproduction.fem import compat

    model = problem.model
    if model.comm.size != 1:
        raise InputError("deformed_section: plotting runs on one process")
    problem.load(x, problem.p)
    model.remove_translation()
    V1 = compat.function_space(model.msh, compat.vector_element(model.msh, 1))
    u1 = fem.Function(V1)
    u_expr = model.w.sub(0).collapse() if model.has_potential else model.w
    u1.interpolate(u_expr)
    n_cells = model.msh.topology.index_map(2).size_local
    triangles = np.asarray(V1.dofmap.list.array).reshape(-1, 3)[:n_cells]
    coords = V1.tabulate_dof_coordinates()[:, :2]
    layer = np.zeros(n_cells, dtype=int)
    layer[model.cell_tags.indices] = model.cell_tags.values
    u = u1.x.array.reshape(-1, 2)
    problem.load(x, problem.p)
    return {"X": coords, "u": u, "triangles": triangles, "layer": layer}
