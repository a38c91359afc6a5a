"""Bifurcation detection on the finite-element fundamental branch by the eigenvalues of the tangent.

Independent of the impedance method: only the model, Newton and SLEPc are used.

The path.  The fundamental branch is followed under cavity-volume control: the mean inner stretch
lambda_bar = (V_cav/V_cav(0))^(1/3) is stepped and the load being varied (P̄ at fixed V̄, or V̄ at fixed P̄) is
an unknown of the bordered Newton system.  Volume grows monotonically along the branch, so the path passes
the snap-through fold of the pressure (the extension case) without any special treatment, and on the
symmetric branch lambda_bar is exactly lambda_i.

Events.  At every point the eigenvalues of the pressure-controlled tangent K nearest to zero are computed with
their Legendre modes (eigen.py).  An eigenvalue of mode m changing sign between two points is a zero
crossing (a sharp dip of |e| without sign change, the mark of a slightly imperfect bifurcation, is examined
too); it is located from samples on both sides, never at the singular point itself (`_locate`), to better
than 1e-4 in the load.  Steps aim just past the predicted zero of a falling eigenvalue.  At a crossing K has
a null vector phi:
  * m = 0 (phi radially symmetric, dV_cav[phi] != 0): a fold (limit point) of the load, where
    dload/dlambda_i = 0 (checked: that derivative changes sign in the same bracket);
  * m >= 1 (dV_cav[phi] = 0 by orthogonality of the Legendre polynomials): a bifurcation, the load being
    regular there.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI

from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import Geometry, Material


@dataclass(frozen=True)
class DetectSettings:
    side: str = "compression"  # compression: lambda_i decreases; extension: it increases
    step: float = 0.01  # initial step in lambda_bar
    step_min: float = 1e-5
    step_max: float = 0.01
    locate_step: float = 1e-3  # smallest step aimed at a predicted crossing
    locate_spacing: float = 1e-3  # first sample spacing in lambda_bar around a crossing (then / 3)
    lambda_range: tuple = (0.3, 4.0)
    max_steps: int = 400
    max_bifurcations: int = 1  # stop after this many bifurcations (folds do not count)
    nev: int = 6
    ramp_steps: int = 6

    def __post_init__(self):
        if self.side not in ("compression", "extension"):
            raise InputError(f"side {self.side!r}: expected 'compression' or 'extension'")
        if not 0 < self.step_min <= self.step <= self.step_max:
            raise InputError("steps must satisfy 0 < step_min <= step <= step_max")


@dataclass
class BranchPoint:
    """One point of the fundamental branch (plain data; the state is kept only while needed)."""

    lambda_bar: float
    P: float
    V: float
    dload: float  # d(load)/d(lambda_bar) along the branch
    modes: dict  # m -> eigenvalue nearest zero of that mode
    n_unstable: int
    lambda_i: tuple  # (min, max) of |x|/|X| on the inner surface
    state: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        return {"lambda_bar": self.lambda_bar, "P": self.P, "V": self.V, "dload_dlambda": self.dload,
                "n_unstable": self.n_unstable, "lambda_i_min": self.lambda_i[0], "lambda_i_max": self.lambda_i[1],
                "eigenvalues": {str(m): v for m, v in sorted(self.modes.items())}}


class FundamentalBranch:
    """Follows the symmetric branch of a model under volume control and evaluates its spectrum."""

    def __init__(self, model, load: str, settings: DetectSettings, log=None):
        from reproduction.fem.eigen import EigenSolver
        from reproduction.fem.newton import NewtonSolver

        self.model, self.load, self.settings = model, load, settings
        self.newton = NewtonSolver(model)
        self.eigen = EigenSolver(model, nev=settings.nev)
        self.log = log or (lambda msg: None)
        self.eigen_seconds, self.eigen_solves = 0.0, 0

    def point(self, lambda_bar: float, start: BranchPoint | None = None,
              previous: BranchPoint | None = None):
        """(BranchPoint, Spectrum) at lambda_bar, by bordered Newton from `start` (secant predictor with
        `previous`)."""
        from reproduction.fem.newton import cavity_volume_constraint

        model = self.model
        if start is not None:
            state, load = start.state, getattr(start, self.load)
            if previous is not None and previous.lambda_bar != start.lambda_bar:
                f = (lambda_bar - start.lambda_bar) / (start.lambda_bar - previous.lambda_bar)
                state = start.state + f * (start.state - previous.state)
                load = load + f * (load - getattr(previous, self.load))
            model.set_state(state)
            model.set_loads(**{self.load: load})
        target = model.reference_cavity_volume * lambda_bar**3
        report = self.newton.solve_bordered(self.load, cavity_volume_constraint(self.newton, target))
        spectrum = self.eigen.solve()
        self.eigen_seconds += spectrum.seconds
        self.eigen_solves += 1
        # dload/dlambda_bar = dload/dV_cav * dV_cav/dlambda_bar
        dload = report.dparameter * 3 * model.reference_cavity_volume * lambda_bar**2
        loads = model.loads
        return BranchPoint(lambda_bar, loads["P"], loads["V"], dload, spectrum.by_mode(), spectrum.n_unstable,
                           model.inner_stretches(), model.get_state()), spectrum


def _crossings(a: BranchPoint, b: BranchPoint) -> list[int]:
    """Modes whose eigenvalue changed sign from a to b."""
    return sorted(m for m in set(a.modes) & set(b.modes) if a.modes[m] * b.modes[m] < 0)


def _near_misses(a: BranchPoint, b: BranchPoint, c: BranchPoint, ratio: float = 0.25) -> list[int]:
    """Modes whose eigenvalue came close to zero at b without changing sign (an imperfect bifurcation the
    path went round): |e_b| a local minimum below `ratio` times its neighbours, with one sign throughout."""
    out = []
    for m in set(a.modes) & set(b.modes) & set(c.modes):
        ea, eb, ec = a.modes[m], b.modes[m], c.modes[m]
        if ea * eb > 0 and eb * ec > 0 and abs(eb) < ratio * min(abs(ea), abs(ec)):
            out.append(m)
    return sorted(out)


def _ramp(model, newton, load: str, target: float, steps: int, log) -> None:
    """Natural continuation of one load from its current value to `target` (step halving on failure)."""
    const = getattr(model, load)
    value = float(const.value)
    h = (target - value) / steps
    while abs(target - value) > 1e-14:
        nxt = target if abs(target - value) <= abs(h) * (1 + 1e-12) else value + h
        saved = model.get_state()
        try:
            model.set_loads(**{load: nxt})
            newton.solve()
            value = nxt
        except ConvergenceError:
            model.set_state(saved)
            model.set_loads(**{load: value})
            h /= 2
            if abs(h) < 1e-6:
                raise ConvergenceError(f"could not ramp {load}̄ to {target}: stuck at {value}") from None
    log(f"ramp: {load}̄ = {target} reached, lambda_bar = {model.mean_inner_stretch():.6f}")


def _locate(branch: FundamentalBranch, a: BranchPoint, b: BranchPoint, mode: int, spacing: float,
            x: float | None = None):
    """The zero crossing of the eigenvalue e of `mode` between the branch points a and b.

    The discrete fundamental branch is not exactly spherical (the axisymmetric discretisation error near the
    poles has small even-m content; odd m vanish by the mesh's mirror symmetry), so an even-mode bifurcation
    is slightly imperfect: near it the branch splits into two nearby paths on which
    e^2 = a^2 (lambda - lambda_c)^2 + O(imperfection), and Newton may land on either.  Both share the vertex
    of e^2, which is the crossing of the perfect problem, so the crossing is located as the minimum of a
    quartic fitted to e^2 on six samples lambda_c + k h, k = +-1, +-2, +-3 (never at the singular point
    itself), twice, h shrinking by 3.  The load there is interpolated by a cubic through the same samples.
    x: first estimate (default: the secant root of e between a and b).
    Returns (load, lambda_c, gap, samples), gap = sqrt(min e^2): 0 for a perfect bifurcation.
    """
    fa, fb = a.modes[mode], b.modes[mode]
    if x is None:
        x = (a.lambda_bar * fb - b.lambda_bar * fa) / (fb - fa)
    h = min(spacing, abs(b.lambda_bar - a.lambda_bar) / 4)
    samples = []
    for _ in range(2):
        pts = []
        for k in (-3, -2, -1, 1, 2, 3):
            near, far = (a, b) if abs(x + k * h - a.lambda_bar) < abs(x + k * h - b.lambda_bar) else (b, a)
            c, spectrum = branch.point(x + k * h, start=near, previous=far)  # interpolated states
            if mode in c.modes:
                pts.append((c, spectrum))
        if len(pts) < 5:
            raise ConvergenceError(f"the eigenvalue of mode {mode} left the computed window near lambda_bar = {x}")
        lam = np.array([c.lambda_bar for c, _ in pts]) - x
        e = np.array([c.modes[mode] for c, _ in pts])
        branch.log(f"    locate m = {mode}: " + ", ".join(f"({x + l:.6f}, {v:.4g})" for l, v in zip(lam, e)))
        quartic = np.polynomial.Polynomial.fit(lam, e**2, 4)
        crit = quartic.deriv().roots()
        crit = crit[np.isreal(crit)].real
        crit = crit[np.abs(crit) <= 3 * h]
        if crit.size == 0:
            raise ConvergenceError(f"no minimum of the squared eigenvalue of mode {mode} near lambda_bar = {x}")
        best = crit[np.argmin(quartic(crit))]
        gap = math.sqrt(max(0.0, float(quartic(best))))
        x = x + best
        samples = pts
        h /= 3
    lam = np.array([c.lambda_bar for c, _ in samples]) - x
    load = np.array([getattr(c, branch.load) for c, _ in samples])
    value = float(np.polynomial.Polynomial.fit(lam, load, 3)(0.0))
    return value, float(x), gap, samples


def detect_bifurcations(geometry: Geometry, material: Material, V: float | None = None, P: float | None = None,
                        side: str = "compression", mesh="coarse", kappa: float = 1e3,
                        settings: DetectSettings | None = None, xdmf: str | None = None,
                        log=None, comm=MPI.COMM_WORLD) -> dict:
    """Bifurcations and folds of the fundamental branch found by the finite elements and SLEPc alone.

    Exactly one of V (fixed voltage, the pressure P̄ varies) and P (fixed pressure, V̄ varies) is given.
    Returns a plain dict: `bifurcations: [{P, V, lambda_i, m, purity}]`, `folds: [{P, V, lambda_i}]`, the DOF
    count, the time, the costs and the branch (`points`).
    """
    from reproduction.fem.model import BalloonModel, ModelOptions

    if (V is None) == (P is None):
        raise InputError("detect: give exactly one of --V (the pressure varies) and --P (the voltage varies)")
    settings = settings or DetectSettings(side=side)
    if settings.side != side:
        settings = DetectSettings(**{**settings.__dict__, "side": side})
    rank0 = comm.rank == 0
    if log is None:
        log = (lambda msg: print(msg, file=sys.stderr, flush=True)) if rank0 else (lambda msg: None)
    start = time.perf_counter()
    load = "P" if V is not None else "V"
    electric = (V not in (None, 0.0)) or load == "V"
    if electric and not geometry.has_de_layer:
        raise InputError("detect: a voltage needs a DE layer (t^d < 1)")
    model = BalloonModel(geometry, material, ModelOptions(kappa=kappa, mesh=mesh, electric=electric), comm)
    branch = FundamentalBranch(model, load, settings, log)
    setup_seconds = time.perf_counter() - start
    log(f"detect: {model.n_dofs} DOFs, mesh {mesh}, set up in {setup_seconds:.1f} s")

    # Reach the fixed load at zero of the other one, then a small voltage if the voltage is the unknown
    # (the bordered system needs dR/dV̄ != 0, and R is even in V̄).
    if load == "P":
        if V:
            _ramp(model, branch.newton, "V", V, settings.ramp_steps, log)
    else:
        if P:
            _ramp(model, branch.newton, "P", P, settings.ramp_steps, log)
        _ramp(model, branch.newton, "V", 0.05, 2, log)

    direction = -1.0 if side == "compression" else 1.0
    lam0 = model.mean_inner_stretch()
    current, _ = branch.point(lam0)
    points = [current]
    previous = None
    bifurcations, folds = [], []
    h = settings.step
    lo, hi = settings.lambda_range
    status = "max steps"
    for step in range(settings.max_steps):
        lam = current.lambda_bar + direction * h
        if not lo < lam < hi:
            status = "lambda range"
            break
        try:
            nxt, _ = branch.point(lam, current, previous)
        except ConvergenceError as err:
            h /= 2
            log(f"  step {step}: Newton failed at lambda_bar = {lam:.6f}, step -> {h:.3g}")
            if h < settings.step_min:
                status = f"step too small ({err})"
                break
            continue
        lowest = min(nxt.modes.items(), key=lambda kv: kv[1]) if nxt.modes else (None, math.nan)
        log(f"  step {step}: lambda_bar = {nxt.lambda_bar:.6f}  {load}̄ = {getattr(nxt, load):.6f}  "
            f"lowest eig {lowest[1]:.4g} (m = {lowest[0]})  unstable {nxt.n_unstable}  "
            f"elapsed {time.perf_counter() - start:.1f} s")
        events = [(m, current, nxt, None) for m in _crossings(current, nxt)]
        if previous is not None:
            events += [(m, previous, nxt, current.lambda_bar) for m in _near_misses(previous, current, nxt)]
        for m, a, b, guess in events:
            try:
                value, lam_c, gap, samples = _locate(branch, a, b, m, settings.locate_spacing, guess)
            except ConvergenceError as err:
                if guess is None:
                    raise
                log(f"  near miss of mode {m} at lambda_bar = {guess:.6f} not confirmed: {err}")
                continue
            near, spectrum = min(samples, key=lambda cs: abs(cs[0].lambda_bar - lam_c))
            loads = {"P": near.P, "V": near.V, load: value}
            event = {"P": loads["P"], "V": loads["V"], "lambda_i": lam_c, "eigenvalue_gap": gap,
                     "sign_change": guess is None}
            if m == 0:
                event["dload_sign_change"] = bool(a.dload * b.dload < 0)
                folds.append(event)
                log(f"  fold at {load}̄ = {value:.6f}, lambda_i = {lam_c:.6f}")
            else:
                pair = next(p for p in spectrum.pairs if p.mode == m)
                event.update({"m": m, "purity": pair.purity})
                bifurcations.append(event)
                log(f"  bifurcation m = {m} at {load}̄ = {value:.6f}, lambda_i = {lam_c:.6f} (gap {gap:.3g})")
                if xdmf:
                    from reproduction.fem.output import write_states
                    write_states(model, xdmf, [("critical", near.state)], modes=[(f"mode_{m}", pair.vector)])
        if len(bifurcations) >= settings.max_bifurcations:
            status = "bifurcation found"
            points.append(nxt)
            break
        previous, current = current, nxt
        points.append(nxt)
        # step control: aim just past the predicted zero crossing of a falling eigenvalue, so that one step
        # brackets it (the crossing is then located by _locate)
        h = min(settings.step_max, h * 1.5)
        for m, v in nxt.modes.items():
            if m in previous.modes:
                slope = (v - previous.modes[m]) / (nxt.lambda_bar - previous.lambda_bar) * direction
                if v * slope < 0:
                    h = min(h, max(settings.locate_step, 1.2 * abs(v / slope)))
        for pt in points[:-2]:
            pt.state = None

    seconds = time.perf_counter() - start
    return {
        "geometry": {"td": geometry.td, "te": geometry.te},
        "material": {"mu_ratio": material.mu_ratio, "Gd": material.Gd, "Ge": material.Ge},
        "fixed": {"V": V} if load == "P" else {"P": P},
        "side": side, "mesh": mesh if isinstance(mesh, str) else str(mesh), "K": kappa,
        "bifurcations": bifurcations, "folds": folds,
        "dofs": model.n_dofs, "ranks": comm.size, "seconds": seconds, "status": status,
        "newton_seconds_per_iteration": branch.newton.seconds_per_iteration(),
        "eigen_seconds_per_solve": branch.eigen_seconds / max(1, branch.eigen_solves),
        "points": [p.to_dict() for p in points],
    }


def detect_for_scene(scene, log=None, comm=MPI.COMM_WORLD) -> list[dict]:
    """`detect_bifurcations` for a Scene: its loading (control and fixed load), side ("both": one run per side),
    mesh density and K/mu (`scene.fem`)."""
    fixed = {"V": scene.loading.V} if scene.loading.control == "P" else {"P": scene.loading.P}
    sides = ("compression", "extension") if scene.stability.side == "both" else (scene.stability.side,)
    return [detect_bifurcations(scene.geometry, scene.material, side=side, mesh=scene.fem.mesh, kappa=scene.fem.K,
                                log=log, comm=comm, **fixed) for side in sides]
