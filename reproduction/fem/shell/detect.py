"""Bifurcation detection on the 3D fundamental branch: the (2m+1)-fold crossing and its degree m.

Independent of the impedance method: only the 3D model, the continuation's corrector and SLEPc are used.

The path.  After the fixed load is ramped at zero of the stepped one (`problem.ramp`), the branch
is sampled at points chosen by the mean inner stretch lambda_bar (monotone along the fundamental branch, also
through a fold of the load).  Each point costs a 3D eigen-solve, so the steps are not the axisymmetric
detection's small uniform ones: each degree's lowest eigenvalue, extrapolated linearly in lambda_bar from the last
two points, predicts where it reaches zero, and the step lands short of the nearest such zero, outside its zone
(`_next_stretch`; at most MAX_STEP_RATIO times the last step, the first `fem.ds`, and after a corrector failed at most
REFUSED_SHARE of the failed step); once the zero is near, the step jumps
over the zone to land just past it.  A point is predicted from the last one by the radially symmetric
increment (the nodes moved by the radial solution's change of hoop stretch, the load by its change of P̄:
`reproduction.physics.radial`, only a predictor; the potential and the pressures by the secant of the last two points)
and corrected by the continuation's Newton on the hyperplane through the prediction
(`continuation.bordered_newton`), so that long steps converge in a few iterations.

The zone.  On a sphere the 2m+1 modes Y_m^k share their threshold; the discrete shell is not a sphere (its
surface mesh is unstructured), so its fundamental branch carries a small content of every Y_m^k and each
bifurcation is imperfect: within a fraction of a percent of the load from the crossing the tangent is nearly
singular in the critical directions, Newton's basin shrinks and the arclength path turns onto the nearby
branches.  No point is therefore computed within ZONE |P̄| of a predicted crossing (the axisymmetric detection
never converges at the singular point either).

The crossing.  A bracket [a, b] (n_unstable, the MUMPS inertia, grew between two points) is narrowed, sampling
the path between a and b (a point on a hyperplane along the secant, outside the zones), until every eigenvalue
that changed sign in it has one degree m and it spans at most WINDOW |P̄|.  The crossing P̄_c is the zero of the
mean of the 2m+1 lowest degree-m eigenvalues, linear between a and b (a cluster's mean is smooth where its
members cross each other; the eigenvalues are linear in the load to 1e-3 there), and `split` the spread of the
members' own zeros.  The multiplicity is the number of eigenvalues that cross together: whose zeros, linear
through a and b, lie within WINDOW |P̄| of the first one's (a bracket may be shorter than the window, so counting
only the sign changes between a and b would depend on where the samples fell: on the coarse t^e = 0.9 bilayer 5
of the 9 degree-4 eigenvalues changed sign in a bracket of 1.7% of the load, the nine zeros spread over 2.9%).
m and its purity are the spherical-harmonic content of the span of those eigenvectors at b
(`harmonics.degree_energies` of their u_R, summed), and `rank` the numerical rank of their degree-m coefficients
(2m+1 when they span the whole of Y_m).  Degree 0 (the breathing mode, dV_cav != 0) is a
fold of the load (the path turns there).

Bifurcations and folds are listed in the order met; `first` is the first bifurcation.  A stall before any
bifurcation raises ConvergenceError: it is never "no bifurcation".
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI

from reproduction import continuation
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.axisymmetric.problem import ramp
from reproduction.fem.fields import write_states
from reproduction.fem.shell.problem import ShellProblem, model_for
from reproduction.fem.steps import arclength_settings, direction_of
from reproduction.log import get
from reproduction.physics import harmonics, radial
from reproduction.physics.radial import stretch_window

LOG = get(__name__)
#: relative width in the load of the window in which eigenvalues "cross together" (the multiplicity)
WINDOW = 0.03
#: no point is computed within this relative distance in the load from a predicted crossing
ZONE = 0.005
#: far from the predicted next zero eigenvalue a step goes this part of the way (the prediction improves as
#: it nears); once within a window it jumps to twice the zone past it, so that one step brackets the crossing
LAND_SHORT = 0.8
#: a step is at most this many times the previous one
MAX_STEP_RATIO = 3.0
#: after a corrector failed, steps stay below this share of the failed step (each failure costs a dozen
#: factorisations: on a bilayer the 3x growth went back to a too long step after every success)
REFUSED_SHARE = 0.5
#: the narrowing of a bracket stops after this many samples (then the bracket is reported as it is)
MAX_SAMPLES = 8


@dataclass
class Sample:
    """One corrected point of the fundamental branch with its spectrum; sigma: arclength from the start."""

    x: np.ndarray
    p: float
    sigma: float
    tangent_p: float
    spectrum: object
    data: dict = field(default_factory=dict)

    @property
    def n_unstable(self) -> int:
        return self.spectrum.n_unstable

    def summary(self) -> dict:
        d = self.data
        return {"P": d["P"], "V": d["V"], "lambda_bar": d["lambda_bar"], "lambda_i_min": d["lambda_i_min"],
                "lambda_i_max": d["lambda_i_max"], "tangent_p": self.tangent_p, "n_unstable": self.n_unstable,
                "eigenvalues": [[float(q.value), int(q.degree)] for q in self.spectrum.pairs]}


def _check(scene, side: str) -> None:
    ld = scene.loading
    if scene.fem.model != "3d":
        raise InputError(f"fem.model = {scene.fem.model!r}: the 3D detection runs the 3D model (fem.model = '3d')")
    if ld.control not in ("P", "V"):
        raise InputError(f"control {ld.control!r}: the 3D detection follows a pressure- or voltage-controlled path")
    if side not in ("compression", "extension"):
        raise InputError(f"side {side!r}: expected compression or extension")
    if ld.control == "V" and side != "extension":
        raise InputError("a voltage-controlled path only inflates: side must be extension")


class _Branch:
    """The samples of the fundamental branch and how to compute more."""

    def __init__(self, problem, settings: continuation.Settings, log, scene):
        self.problem, self.s, self.log, self.scene = problem, settings, log, scene
        model = problem.model
        self._R = np.linalg.norm(model.node_X, axis=1)  # nominal radii of the displacement nodes

    def radial_displacement(self, lam: float) -> np.ndarray:
        """The owned state entries of the radial solution's displacement (hoop stretch - 1) X at lambda_i = lam
        (zero potential and pressures): what a radially symmetric step adds to a state."""
        model, g = self.problem.model, self.scene.geometry
        values = np.zeros(model.n_local)
        stretch = radial.hoop_stretch(self._R, lam, g.R_i) - 1.0
        values[model.node_dofs] = stretch[:, None] * model.node_X_actual
        return values[: model.n_owned]

    def _other_fields(self) -> np.ndarray:
        """A mask of the owned state entries that are not displacements (the potential, the pressures)."""
        model = self.problem.model
        mask = np.ones(model.n_owned, dtype=bool)
        u = model.node_dofs.ravel()
        mask[u[u < model.n_owned]] = False
        return mask

    def radial_load(self, lam: float) -> float:
        g, mat, ld = self.scene.geometry, self.scene.material, self.scene.loading
        if ld.control == "P":
            return float(radial.pressure(lam, ld.V, g, mat))
        return float(radial.voltage(lam, ld.P, g, mat))

    def advance(self, a: Sample, lam: float, before: Sample | None = None) -> Sample:
        """The branch point near lambda_bar = lam, predicted from a by the radially symmetric increment of the
        displacement and the load (the potential and the pressures by the secant through `before`, linear in
        lambda_bar) and corrected on the hyperplane through the prediction orthogonal to the step."""
        lam_a = a.data["lambda_bar"]
        dx = self.radial_displacement(lam) - self.radial_displacement(lam_a)
        if before is not None:
            others = self._other_fields()
            dx[others] = (a.x - before.x)[others] * (lam - lam_a) / (lam_a - before.data["lambda_bar"])
        dp = self.radial_load(lam) - self.radial_load(lam_a)
        if not np.isfinite(dp):
            raise ConvergenceError(f"no radially symmetric state at lambda_i = {lam:.6g} to predict from")
        direction = continuation.unit_vector(self.problem, self.s, dx, dp)
        corr = continuation.bordered_newton(self.problem, a.x + dx, a.p + dp, direction, self.s)
        ds = continuation.arclength_norm(self.problem, self.s, corr.x - a.x, corr.p - a.p)
        return self.sample(corr.x, corr.p, a.sigma + ds, corr.tangent[1])

    def sample(self, x, p, sigma: float, tangent_p: float) -> Sample:
        spectrum = self.problem.spectrum(x, p)
        data = self.problem.observables(x, p)
        return Sample(np.array(x, copy=True), float(p), sigma, tangent_p, spectrum, data)

    def corrected(self, a: Sample, direction, ds: float, start: Sample | None = None) -> Sample:
        """The point on the hyperplane orthogonal to `direction` at arclength ds from a (Newton from `start`)."""
        tx, tp = direction
        corr = continuation.bordered_newton(self.problem, a.x + ds * tx, a.p + ds * tp, direction, self.s,
                                            start=None if start is None else (start.x, start.p))
        return self.sample(corr.x, corr.p, a.sigma + ds, corr.tangent[1])

    def secant(self, a: Sample, b: Sample):
        return continuation.unit_vector(self.problem, self.s, b.x - a.x, b.p - a.p)

    def between(self, a: Sample, b: Sample, t: float) -> Sample:
        """The branch point at the fraction t of the secant from a to b, Newton from the secant's point (a
        bracket is short: the chord stays near the branch, and no tangent is taken near the singular point)."""
        direction = self.secant(a, b)
        length = continuation.arclength_norm(self.problem, self.s, b.x - a.x, b.p - a.p)
        out = self.corrected(a, direction, t * length)
        out.sigma = a.sigma + t * (b.sigma - a.sigma)
        return out


def _first_zero(a: Sample, b: Sample) -> float:
    """The fraction of [a, b] at which the first eigenvalue to cross zero does (linear in each, sorted values)."""
    ea, eb = np.sort(a.spectrum.values), np.sort(b.spectrum.values)
    k = min(len(ea), len(eb))
    crossing = [(ea[i] / (ea[i] - eb[i])) for i in range(k) if ea[i] > 0 > eb[i]]
    return float(min(crossing)) if crossing else 0.5


def _crossing_together(a: Sample, b: Sample) -> int:
    """How many eigenvalues positive at a have their zero, linear through a and b (sorted values), within WINDOW
    of the load of the first that changes sign in [a, b]."""
    ea, eb = np.sort(a.spectrum.values), np.sort(b.spectrum.values)
    k = min(len(ea), len(eb))
    falling = [i for i in range(k) if ea[i] > 0 and eb[i] < ea[i]]
    loads = np.array([a.p + ea[i] / (ea[i] - eb[i]) * (b.p - a.p) for i in falling])
    first = a.p + _first_zero(a, b) * (b.p - a.p)
    return int(np.count_nonzero(np.abs(loads - first) <= WINDOW * abs(first)))


def _crossed_degrees(a: Sample, b: Sample) -> set:
    """Degrees of the eigenvectors at b whose eigenvalues are negative there and were not at a (by count)."""
    n_a, n_b = a.n_unstable, b.n_unstable
    below = [q for q in b.spectrum.pairs if q.value < 0]
    return {int(q.degree) for q in below[n_a:n_b]} if n_b > n_a else set()


def _cluster_mean(sample: Sample, m: int) -> float:
    values = sorted(q.value for q in sample.spectrum.pairs if q.degree == m)[: 2 * m + 1]
    if not values:
        raise ConvergenceError(f"no eigenvalue of degree {m} among the {len(sample.spectrum.pairs)} computed at "
                               f"P̄ = {sample.p:.6g}: raise fem.nev_3d")
    return float(np.mean(values))


def _subspace(sample: Sample, count: int) -> tuple[int, float, int]:
    """(m, purity, rank of its coefficients) of the span of the `count` lowest eigenvectors at the sample."""
    pairs = sample.spectrum.pairs[:count]
    c = np.column_stack([q.coefficients for q in pairs])
    m, purity = harmonics.dominant_degree(c)
    block = c[m * m:(m + 1) ** 2]
    s = np.linalg.svd(block, compute_uv=False)
    rank = int(np.count_nonzero(s > 1e-2 * s[0])) if s.size and s[0] > 0 else 0
    return m, purity, rank


def _locate(branch: _Branch, a: Sample, b: Sample, load: str) -> dict:
    """The crossing in the bracket [a, b] (the module docstring): a dict of plain data."""
    samples = 0
    while True:
        degrees = _crossed_degrees(a, b)
        if len(degrees) == 1:
            m = next(iter(degrees))
            fa, fb = _cluster_mean(a, m), _cluster_mean(b, m)
            t = fa / (fa - fb) if fa != fb else 0.5
            p_c = a.p + t * (b.p - a.p)
            if abs(b.p - a.p) <= WINDOW * abs(p_c) or m == 0:
                break
            t_next = _outside_zone(a, b, t)
        else:
            t_next = _outside_zone(a, b, _first_zero(a, b))
        if samples >= MAX_SAMPLES or t_next is None:
            raise ConvergenceError(f"the crossing between {load}̄ = {a.p:.6g} and {b.p:.6g} could not be isolated "
                                   f"(degrees {sorted(_crossed_degrees(a, b))} cross there)")
        c = branch.between(a, b, t_next)
        samples += 1
        branch.log(f"    bracket sample {load}̄ = {c.p:.6g}: {c.n_unstable} unstable")
        if c.n_unstable > a.n_unstable:
            b = c
        else:
            a = c
    lam_c = a.data["lambda_bar"] + t * (b.data["lambda_bar"] - a.data["lambda_bar"])
    other = "V" if load == "P" else "P"
    together = _crossing_together(a, b)
    event = {load: float(p_c), other: float(a.data[other]), "lambda_i": float(lam_c),
             "path_turns": bool(a.tangent_p * b.tangent_p < 0), "multiplicity": together}
    if m == 0:
        return {**event, "kind": "fold", "m": 0}
    degree, purity, rank = _subspace(b, a.n_unstable + together)
    branch.log(f"    {load}̄ = {a.p:.6g} .. {b.p:.6g}: {event['multiplicity']} eigenvalues cross, degree {degree} "
               f"(purity {purity:.3f}, rank {rank})")
    return {**event, "kind": "bifurcation", "m": degree, "purity": purity, "rank": rank, "split": _split(a, b, m),
            "window": [float(a.p), float(b.p)], "bracket": (a, b)}


def _outside_zone(a: Sample, b: Sample, t: float) -> float | None:
    """The fraction of [a, b] nearest t whose load is at least ZONE |P̄| from the load at t and from both ends:
    just past the predicted zero if there is room, else just before it (None: the bracket is too short)."""
    p_t = a.p + t * (b.p - a.p)
    gap = ZONE * abs(p_t) / abs(b.p - a.p)  # the zone as a fraction of the bracket
    for candidate in (t + 2 * gap, t - 2 * gap):
        if gap <= candidate <= 1 - gap:
            return candidate
    return None


def _split(a: Sample, b: Sample, m: int) -> float:
    """The spread of the crossings of the 2m+1 lowest degree-m eigenvalues, linear between a and b, relative
    to the load: how far the discretisation splits the (2m+1)-fold crossing."""
    ea = np.sort([q.value for q in a.spectrum.pairs if q.degree == m])[: 2 * m + 1]
    eb = np.sort([q.value for q in b.spectrum.pairs if q.degree == m])[: 2 * m + 1]
    k = min(len(ea), len(eb))
    t = ea[:k] / (ea[:k] - eb[:k])
    p = a.p + t * (b.p - a.p)
    return float((p.max() - p.min()) / abs(np.mean(p)))


def detect(scene, side: str, log=None, comm=MPI.COMM_WORLD, xdmf: str | None = None, mesh=None) -> dict:
    """The bifurcations and folds of the 3D finite-element fundamental branch of `scene` on `side`.

    Reads the geometry, material, loading (control, fixed load, lambda_range) and `scene.fem` (mesh, K,
    solver, ds, ds_min, max_steps, max_bifurcations, nev_3d); `mesh` (a name or `mesh3d.Density3D`) overrides
    the mesh.  Returns plain data with the keys of the axisymmetric detection: `bifurcations` [{P, V, lambda_i,
    m, multiplicity, purity, rank, split, window}] and `folds` [{P, V, lambda_i}] in the order met, `first`,
    `status`, `dofs`, `ranks`, `seconds`, the costs and the branch points.  `xdmf`: write the state at the far
    edge of the first crossing and its null vectors."""
    return run_detection(scene, side, log, comm, xdmf, mesh).out


@dataclass
class Detection:
    """What `detect` found (`out`, plain data) and what a study going on from there needs: the problem at the
    last state it computed and, for each bifurcation in `out`, its bracket (the samples just before and just past
    the crossing, with their spectra)."""

    out: dict
    problem: object
    brackets: list
    samples: list = field(default_factory=list)  # the path's samples, in `out["points"]`'s order (their states)


def run_detection(scene, side: str, log=None, comm=MPI.COMM_WORLD, xdmf: str | None = None, mesh=None) -> Detection:
    """`detect`, keeping the problem and the brackets of the crossings."""
    _check(scene, side)
    rank0 = comm.rank == 0
    # progress (the set-up, each point, fold and bifurcation) at INFO; a refused step and the bracket samples at
    # DEBUG (--verbose); a caller's `log` takes both
    detail = log
    if log is None:
        log, detail = (LOG.info, LOG.debug) if rank0 else ((lambda msg: None),) * 2
    ld, f = scene.loading, scene.fem
    load = ld.control
    start = time.perf_counter()
    model = model_for(scene, comm, mesh)
    problem = ShellProblem(model, load, solver=f.solver, nev=f.nev_3d)
    log(f"detect 3d: {model.n_dofs} DOFs on {comm.size} rank(s), mesh {f.mesh if mesh is None else mesh}, "
        f"set up in {time.perf_counter() - start:.1f} s")
    other, fixed = ("V", ld.V) if load == "P" else ("P", ld.P)
    if fixed != 0.0:
        ramp(problem, other, fixed)
    if load == "V":  # R is even in V̄: the path starts from a small voltage, where dR/dV̄ != 0
        ramp(problem, "V", 0.05)
    lo, hi = stretch_window(scene)
    direction = direction_of(side)
    s = arclength_settings(f, direction)
    branch = _Branch(problem, s, detail, scene)
    x0, p0 = problem.state(), problem.p
    tangent = continuation.tangent_at(problem, x0, p0, (np.zeros_like(x0), float(direction)), s)
    samples = [branch.sample(x0, p0, 0.0, tangent[1])]
    bifurcations, folds, brackets, status = [], [], [], "max steps"
    step_size, refused = f.ds, math.inf  # refused: the shortest step whose corrector failed
    for step in range(f.max_steps):
        last = samples[-1]
        target = last.data["lambda_bar"] + direction * step_size
        try:
            new = branch.advance(last, target, samples[-2] if len(samples) > 1 else None)
        except ConvergenceError as err:
            refused = min(refused, step_size)
            step_size /= 2
            detail(f"  step {step}: no point at lambda_bar = {target:.6f}, step -> {step_size:.3g} ({err})")
            if step_size < f.ds_min:
                status = "step too small"
                if not bifurcations:
                    raise ConvergenceError(f"the 3D fundamental branch stalled at {load}̄ = {last.p:.6g}, "
                                           f"lambda_i = {last.data['lambda_bar']:.6g}: {err}") from None
                break
            continue
        lowest = min(new.spectrum.pairs, key=lambda q: q.value)
        log(f"  step {step}: {load}̄ = {new.p:.6g}  lambda_bar = {new.data['lambda_bar']:.6f}  lowest eigenvalue "
            f"{lowest.value:.4g} (degree {lowest.degree})  unstable {new.n_unstable}  "
            f"elapsed {time.perf_counter() - start:.0f} s")
        if new.n_unstable > last.n_unstable:
            found = _locate(branch, last, new, load)
            if found["kind"] == "fold":
                folds.append({k: found[k] for k in ("P", "V", "lambda_i", "path_turns")})
                log(f"  fold at {load}̄ = {found[load]:.6f}")
            else:
                brackets.append(found.pop("bracket"))
                critical = brackets[-1][1]
                bifurcations.append(found)
                log(f"  bifurcation m = {found['m']} ({found['multiplicity']} eigenvalues) at {load}̄ = "
                    f"{found[load]:.6f}, lambda_i = {found['lambda_i']:.6f}")
                if xdmf and len(bifurcations) == 1:
                    crossing = critical.spectrum.pairs[:found["multiplicity"]]
                    modes = [(f"mode_{k}", q.vector) for k, q in enumerate(crossing)]
                    write_states(model, xdmf, [("critical", critical.x)], modes, degree=2)
                if len(bifurcations) >= f.max_bifurcations:
                    samples.append(new)
                    status = "bifurcation found"
                    break
        samples.append(new)
        if not lo < new.data["lambda_bar"] < hi:
            status = "lambda range"
            break
        step_size = min(_next_stretch(samples, step_size), REFUSED_SHARE * refused)
    seconds = time.perf_counter() - start
    counts = problem.counts
    out = {"geometry": scene.part("geometry")["geometry"], "material": scene.part("material")["material"],
           "fixed": {other: fixed}, "side": side, "model": "3d", "mesh": str(f.mesh if mesh is None else mesh),
           "K": f.K, "solver": f.solver, "bifurcations": bifurcations, "folds": folds,
           "first": bifurcations[0] if bifurcations else None, "dofs": model.n_dofs, "ranks": comm.size,
           "seconds": seconds, "status": status, "factorisations": counts["factorisations"],
           "eigen_solves": counts["eigen"],
           "eigen_seconds_per_solve": problem.seconds["eigen"] / max(1, counts["eigen"]),
           "newton_seconds": problem.seconds["newton"], "points": [smp.summary() for smp in samples]}
    if not bifurcations:
        out["reason"] = (f"no bifurcation of the 3D fundamental branch between lambda_i = "
                         f"{samples[0].data['lambda_bar']:.6g} and {samples[-1].data['lambda_bar']:.6g} ({status})")
    return Detection(out, problem, brackets, samples)


def _next_stretch(samples: list, step: float) -> float:
    """The next step in lambda_bar: each degree's lowest eigenvalue, linear in lambda_bar through the last two
    samples, predicts where it reaches zero; the step lands LAND_SHORT of the way to the nearest such zero, or
    at most at its zone's near edge, while the zero is more than a window away, and twice the zone past it once
    it is nearer; at most MAX_STEP_RATIO times the last step."""
    if len(samples) < 2:
        return MAX_STEP_RATIO * step
    a, b = samples[-2], samples[-1]
    la, lb = a.data["lambda_bar"], b.data["lambda_bar"]
    distances = []
    for l in {q.degree for q in b.spectrum.pairs} & {q.degree for q in a.spectrum.pairs}:
        ea = min(q.value for q in a.spectrum.pairs if q.degree == l)
        eb = min(q.value for q in b.spectrum.pairs if q.degree == l)
        if eb < ea and eb > 0:
            distances.append(eb * abs(lb - la) / (ea - eb))
    if not distances:
        return MAX_STEP_RATIO * step
    d = min(distances)
    per_load = abs(lb - la) / max(abs(b.p - a.p), 1e-300)  # |d lambda_bar / dp|
    zone, window = (f * abs(b.p) * per_load for f in (ZONE, WINDOW))
    ahead = min(LAND_SHORT * d, d - zone) if d > window else d + 2 * zone
    return min(ahead, MAX_STEP_RATIO * step)
