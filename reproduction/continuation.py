"""Numerical continuation of F(x, p) = 0 in one parameter p, independent of any discretisation.

Three separate pieces with narrow interfaces (in the spirit of BifurcationKit.jl):

* the problem (`Problem` below): the residual F, a factorised Jacobian J = dF/dx that solves for several
  right-hand sides, dF/dp, the inner product of states (a finite-element problem does its own MPI
  reduction there), and optionally observables and the eigenvalues of J nearest to zero;
* the algorithm (`natural`, `pseudo_arclength`): predictor, corrector, step control, stopping rules;
* the branch (`reproduction.branch.Branch`): the points as data, saved as they are found, resumable.

Pseudo-arclength (Keller; Seydel, Practical Bifurcation and Stability Analysis, ch. 4).  Unknowns (x, p) with
the metric ||(dx, dp)||^2 = w <dx, dx> + dp^2 (w = `Settings.state_weight`).  From a point (x_k, p_k) with unit
direction tau_k = (tau_x, tau_p), the predictor is (x_k, p_k) + ds tau_k (tangent predictor) or the same with
tau_k the normalised secant of the last two points (secant predictor).  The corrector solves

    F(x, p) = 0,    N(x, p) = w <tau_x, x - x_pred> + tau_p (p - p_pred) = 0

(the hyperplane through the prediction orthogonal to tau_k) by Newton's method on the bordered system

    [ J        F_p   ] [dx]     [F]
    [ w tau_x  tau_p ] [dp] = - [N],

solved by block elimination with one factorisation of J: J a = F and J b = F_p, then
dp = (w <tau_x, a> - N) / (tau_p - w <tau_x, b>) and dx = -a - dp b.  The tangent at the new point comes free
from the last iteration: it is proportional to (-b, 1), oriented along the previous direction.

Step control.  A failed corrector (no convergence in `max_iterations`, a growing residual, a non-finite value)
halves ds and retries from the last accepted point.  A converged step is still refused, and ds halved, when
(i) the tangent turned by more than `max_angle` between the last point and the new one (the curvature seen in
one step), (ii) the corrector moved further than `max_corrector_ratio` ds from the prediction, or (iii) the
tracked eigenvalues changed too much: more than one crossed zero, or one jumped by more than
`max_eigen_change` relative to max(|lambda|, `eigen_floor`).  Together they keep a large step from landing on
another branch past a sharp turning point (the trap of a subcritical branch): a step is taken only where the
path is resolved.  Steps shorter than `unchecked_ds` escape (i) and (ii) (at that scale a large turn means a
singular point of the path, e.g. a secondary bifurcation, which no shorter step resolves; such a step is
flagged "sharp").  After two refusals in a row the secant predictor gives way to the tangent (at a sharp
corner the last secant is a poor direction at any step size).  A zero crossing of an eigenvalue is in
addition bracketed by halving until the bracketing step is at most `locate_ds`, then flagged as an event
("fold" if tau_p changed sign, "bifurcation" otherwise); `branch_switching.locate_crossing` refines it.  After
an easy step (at most `easy_iterations` Newton iterations and an angle below max_angle/2) ds grows by
`growth` up to `ds_max`.  When ds would fall below `ds_min` the run stops with status "step too small".  The
run also stops after `max_steps` points, when p leaves [p_min, p_max] (the last point, outside, is kept), or
when `stop(point)` says so.  `safeguards=False` keeps only the halving on corrector failure (the bare
algorithm, to show what the safeguards prevent).

Newton convergence: ||F|| <= atol, or ||F|| <= rtol ||F(prediction)||, or a step below stol (in the
arclength metric) with ||F|| <= 1e3 atol (the residual's rounding floor on fine meshes and large stretches).
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from reproduction.branch import Branch, Point
from reproduction.errors import ConvergenceError, InputError
from reproduction.progress import Progress


class LinearSolve(Protocol):
    def __call__(self, rhs: Sequence[np.ndarray]) -> list[np.ndarray]: ...


class Problem(Protocol):
    """What the continuation needs from a problem.  States are numpy arrays (under MPI: the owned entries).

    Required: `residual(x, p)`, `jacobian(x, p)` (factorise J(x, p) once, return a function solving
    J y = r for a list of right-hand sides), `dF_dp(x, p)`, `inner(a, b)`.
    Optional: `residual_norm(r)` (default sqrt(inner(r, r))), `observables(x, p) -> dict of floats`,
    `eigenvalues(x, p) -> array` (the few eigenvalues of J nearest to zero, ascending; their signs mark
    stability changes).
    """

    def residual(self, x: np.ndarray, p: float) -> np.ndarray: ...
    def jacobian(self, x: np.ndarray, p: float) -> LinearSolve: ...
    def dF_dp(self, x: np.ndarray, p: float) -> np.ndarray: ...
    def inner(self, a: np.ndarray, b: np.ndarray) -> float: ...


@dataclass(frozen=True)
class Settings:
    """Step sizes are arclengths in the metric w <dx, dx> + dp^2 (for `natural`: steps in p)."""

    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.1
    direction: int = -1  # initial sign of dp
    p_min: float = -math.inf
    p_max: float = math.inf
    max_steps: int = 200
    predictor: str = "secant"  # "secant" or "tangent"
    state_weight: float = 1.0
    # Newton corrector
    atol: float = 1e-9
    rtol: float = 1e-12  # relative to the residual at the prediction
    stol: float = 1e-11  # or: a Newton step this small (arclength metric) with a residual below 1e3 atol
    max_iterations: int = 12
    divergence: float = 1e3  # a residual this many times the prediction's is a failure
    # step control
    easy_iterations: int = 3
    growth: float = 2.0
    max_angle: float = 0.3  # radians between successive directions
    max_corrector_ratio: float = 0.5
    max_eigen_change: float = 1.0
    eigen_floor: float = 1e-3
    locate_ds: float = 1e-3  # a zero crossing is bracketed by a step at most this long
    unchecked_ds: float = 1e-4  # steps this short are not refused for their angle or corrector distance
    safeguards: bool = True  # False: the bare algorithm (Newton failure alone halves), for comparison

    def __post_init__(self):
        if self.predictor not in ("secant", "tangent"):
            raise InputError(f"predictor {self.predictor!r}: expected 'secant' or 'tangent'")
        if self.direction not in (-1, 1):
            raise InputError(f"direction = {self.direction}: expected +1 or -1 (the initial sign of dp)")
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            raise InputError(f"step sizes must satisfy 0 < ds_min <= ds <= ds_max, got {self.ds_min}, {self.ds}, "
                             f"{self.ds_max}")
        if not self.p_min < self.p_max:
            raise InputError(f"parameter range [{self.p_min}, {self.p_max}] is empty")
        if self.max_steps < 1 or self.max_iterations < 1:
            raise InputError("max_steps and max_iterations must be >= 1")

    def to_dict(self) -> dict:
        return {k: (str(v) if isinstance(v, float) and math.isinf(v) else v) for k, v in asdict(self).items()}


@dataclass
class Result:
    """The branch and why the run stopped."""

    branch: Branch
    status: str
    steps: int = 0
    rejected: int = 0
    newton_iterations: int = 0
    seconds: float = 0.0
    events: list = field(default_factory=list)


# --- small helpers on (x, p) pairs -----------------------------------------------------------------
def arclength_norm(problem, s: Settings, dx: np.ndarray, dp: float) -> float:
    """||(dx, dp)|| = sqrt(w <dx, dx> + dp^2)."""
    return math.sqrt(max(s.state_weight * problem.inner(dx, dx), 0.0) + dp * dp)


def _dot(problem, s: Settings, a: tuple, b: tuple) -> float:
    return s.state_weight * problem.inner(a[0], b[0]) + a[1] * b[1]


def unit_vector(problem, s: Settings, dx: np.ndarray, dp: float) -> tuple[np.ndarray, float]:
    """(dx, dp) normalised in the arclength metric w <dx, dx> + dp^2."""
    n = arclength_norm(problem, s, dx, dp)
    if not n > 0:
        raise ConvergenceError("continuation: a zero direction (two equal consecutive points)")
    return dx / n, dp / n


def _residual_norm(problem, r: np.ndarray) -> float:
    if hasattr(problem, "residual_norm"):
        return float(problem.residual_norm(r))
    return math.sqrt(max(problem.inner(r, r), 0.0))


def _angle(problem, s: Settings, a: tuple, b: tuple) -> float:
    c = _dot(problem, s, a, b)
    return math.acos(max(-1.0, min(1.0, c)))


def _converged(norm: float, r0: float, step: float, iteration: int, s: Settings) -> bool:
    """||F|| <= max(atol, rtol ||F_pred||) (after one iteration unless already below atol), or a step below
    stol with ||F|| <= 1e3 atol (the residual has reached its rounding floor)."""
    if norm <= s.atol:
        return True
    if iteration == 0:
        return False
    return norm <= s.rtol * r0 or (step <= s.stol and norm <= 1e3 * s.atol)


@dataclass
class _Correction:
    x: np.ndarray
    p: float
    iterations: int
    tangent: tuple[np.ndarray, float] | None = None


def newton(problem, x: np.ndarray, p: float, s: Settings) -> _Correction:
    """Newton at fixed p from x; ConvergenceError on failure."""
    x = np.array(x, dtype=float, copy=True)
    r = problem.residual(x, p)
    r0 = norm = _residual_norm(problem, r)
    step = math.inf
    for it in range(s.max_iterations + 1):
        if not math.isfinite(norm) or norm > s.divergence * max(r0, s.atol):
            raise ConvergenceError(f"Newton diverged at p = {p:.8g} (residual {norm:.3e} from {r0:.3e})")
        if _converged(norm, r0, step, it, s):
            return _Correction(x, p, it)
        if it == s.max_iterations:
            break
        (dx,) = problem.jacobian(x, p)([r])
        x -= dx
        step = arclength_norm(problem, s, dx, 0.0)
        r = problem.residual(x, p)
        norm = _residual_norm(problem, r)
    raise ConvergenceError(f"Newton: no convergence in {s.max_iterations} iterations at p = {p:.8g} "
                           f"(residual {norm:.3e} from {r0:.3e})")


def bordered_newton(problem, x: np.ndarray, p: float, direction: tuple[np.ndarray, float],
                    s: Settings) -> _Correction:
    """Correct the prediction (x, p) on the hyperplane orthogonal to `direction` through it.

    Returns the converged point and the unit tangent there, oriented like `direction`.  The tangent comes from
    the second solve of the last iteration (at the last iterate but one, which quadratic convergence puts
    within the last, tiny Newton step of the solution), so a converged point costs no extra factorisation.
    """
    tx, tp = direction
    x_pred, p_pred = np.array(x, dtype=float, copy=True), float(p)
    x, p = x_pred.copy(), p_pred
    r = problem.residual(x, p)
    r0 = norm = _residual_norm(problem, r)
    tangent, step = None, math.inf
    for it in range(s.max_iterations + 1):
        if not math.isfinite(norm) or norm > s.divergence * max(r0, s.atol):
            raise ConvergenceError(f"corrector diverged near p = {p:.8g} (residual {norm:.3e} from {r0:.3e})")
        if tangent is not None and _converged(norm, r0, step, it, s):
            return _Correction(x, p, it, tangent)
        if it == s.max_iterations:
            break
        solve = problem.jacobian(x, p)
        a, b = solve([r, problem.dF_dp(x, p)])
        # the tangent at the current iterate: J tx' + F_p tp' = 0, oriented like the predictor direction
        t_new = unit_vector(problem, s, -b, 1.0)
        if _dot(problem, s, t_new, direction) < 0:
            t_new = (-t_new[0], -t_new[1])
        tangent = t_new
        if _converged(norm, r0, step, it, s):  # the prediction itself solves F = 0
            return _Correction(x, p, it, tangent)
        N = s.state_weight * problem.inner(tx, x - x_pred) + tp * (p - p_pred)
        denom = tp - s.state_weight * problem.inner(tx, b)
        if denom == 0 or not math.isfinite(denom):
            raise ConvergenceError(f"corrector: singular bordered system near p = {p:.8g}")
        dp = (s.state_weight * problem.inner(tx, a) - N) / denom
        dx = -a - dp * b
        x = x + dx
        p = p + dp
        step = arclength_norm(problem, s, dx, dp)
        r = problem.residual(x, p)
        norm = _residual_norm(problem, r)
    raise ConvergenceError(f"corrector: no convergence in {s.max_iterations} iterations near p = {p:.8g} "
                           f"(residual {norm:.3e} from {r0:.3e})")


def tangent_at(problem, x: np.ndarray, p: float, orientation: tuple[np.ndarray, float], s: Settings):
    """Unit tangent (tau_x, tau_p) of the branch at a solution, oriented along `orientation`."""
    (b,) = problem.jacobian(x, p)([problem.dF_dp(x, p)])
    t = unit_vector(problem, s, -b, 1.0)
    return t if _dot(problem, s, t, orientation) >= 0 else (-t[0], -t[1])


# --- what is recorded at each point ---------------------------------------------------------------------
def _measure(problem, x, p) -> tuple[dict, np.ndarray | None]:
    data = dict(problem.observables(x, p)) if hasattr(problem, "observables") else {}
    eig = None
    if hasattr(problem, "eigenvalues"):
        eig = np.sort(np.asarray(problem.eigenvalues(x, p), dtype=float))
        data.update({f"eig{k}": float(v) for k, v in enumerate(eig)})
        eig = eig if eig.size else None  # a problem may track none
    return data, eig


def _eigen_verdict(old: np.ndarray | None, new: np.ndarray | None, s: Settings) -> tuple[str, int]:
    """("ok" | "jump" | "crossing", number of eigenvalues that changed sign)."""
    if old is None or new is None or len(old) != len(new):
        return "ok", 0
    crossed = int(abs(np.sum(new < 0) - np.sum(old < 0)))
    if crossed > 1:
        return "jump", crossed
    scale = np.maximum(np.maximum(np.abs(old), np.abs(new)), s.eigen_floor)
    # a crossing eigenvalue passes through zero: compare its change with the larger of the two magnitudes
    if np.any(np.abs(new - old) > s.max_eigen_change * scale) and crossed == 0:
        return "jump", crossed
    return ("crossing" if crossed else "ok"), crossed


def _eigenvalues_of(point: Point) -> np.ndarray | None:
    keys = sorted((k for k in point.data if k.startswith("eig") and k[3:].isdigit()), key=lambda k: int(k[3:]))
    return np.array([point.data[k] for k in keys]) if keys else None


# --- the runs -------------------------------------------------------------------------------------------
def _note(point: Point, branch: Branch, watch: str | None) -> str:
    d = point.data
    extra = f"  {watch}={d[watch]:.5g}" if watch and isinstance(d.get(watch), (int, float)) else ""
    event = f"  [{d['event']}]" if d.get("event") else ""
    return (f"{branch.parameter}={point.p:.6g}{extra}  ds={d.get('ds', math.nan):.3g}  "
            f"newton={d.get('newton', 0)}{event}")


def pseudo_arclength(problem, x0: np.ndarray, p0: float, settings: Settings = Settings(),
                     branch: Branch | None = None, stop: Callable[[Point], bool] | None = None,
                     label: str = "continuation", watch: str | None = None, quiet: bool = False,
                     initial_direction: tuple[np.ndarray, float] | None = None) -> Result:
    """Follow the branch through (x0, p0) (x0 a guess at p0, corrected first) by pseudo-arclength.

    A `branch` that already holds points is resumed from its last two saved states (x0, p0 are then
    ignored).  `initial_direction` (default: dp of sign `settings.direction`) orients the first step, e.g.
    along a null vector for branch switching.  `stop(point)` is asked once for each point (the start and each
    accepted one).  `watch` names an observable shown in the progress line.
    """
    s = settings
    branch = branch if branch is not None else Branch()
    start = time.perf_counter()
    result = Result(branch, "running")
    stream = io.StringIO() if quiet else None  # a quiet run's progress lines go nowhere
    hold = False  # no growth while a zero eigenvalue is being bracketed
    refused = 0  # consecutive refusals: after two, predict along the tangent (a poor secant at a corner)
    if len(branch) == 0:
        corr = newton(problem, x0, p0, s)
        orient = initial_direction or (np.zeros_like(np.asarray(x0, dtype=float)), float(s.direction))
        tangent = tangent_at(problem, corr.x, corr.p, orient, s)
        data, _ = _measure(problem, corr.x, corr.p)
        data.update(step=0, ds=s.ds, newton=corr.iterations, tangent_p=tangent[1], angle=0.0, event="")
        branch.append(corr.p, corr.x, data)
        ds = s.ds
    else:
        last = branch[-1]
        ds = float(last.data.get("ds", s.ds))
        x_last = branch.state(-1)
        if len(branch) >= 2:
            sec = unit_vector(problem, s, x_last - branch.state(-2), last.p - branch[-2].p)
        else:
            sec = (np.zeros_like(x_last), float(s.direction))
        tangent = tangent_at(problem, x_last, last.p, sec, s)
    steps_done = int(branch[-1].data.get("step", len(branch) - 1))
    with Progress(s.max_steps, label, stream=stream, done=steps_done) as progress:
        while True:
            last = branch[-1]
            if not refused:  # a new point: the stopping rules (a refused step retries from the same point)
                status = ("max steps" if steps_done >= s.max_steps else
                          "left parameter range" if not s.p_min <= last.p <= s.p_max else
                          "stopped" if stop is not None and stop(last) else
                          "step too small" if ds < s.ds_min else "")
                if status:
                    result.status = status
                    break
            x_last = branch.state(-1)
            if s.predictor == "secant" and len(branch) >= 2 and refused < 2:
                direction = unit_vector(problem, s, x_last - branch.state(-2), last.p - branch[-2].p)
            else:
                direction = tangent
            x_pred = x_last + ds * direction[0]
            p_pred = last.p + ds * direction[1]
            why, corr, crossed, eig = "", None, 0, None
            try:
                corr = bordered_newton(problem, x_pred, p_pred, direction, s)
            except ConvergenceError as err:
                why = f"corrector failed ({err})"
            if corr is not None:
                result.newton_iterations += corr.iterations
                angle = _angle(problem, s, tangent, corr.tangent)  # curvature seen in one step
                moved = arclength_norm(problem, s, corr.x - x_pred, corr.p - p_pred)
                geometric = s.safeguards and ds > s.unchecked_ds
                if geometric and angle > s.max_angle:
                    why = f"direction turned by {angle:.3f} rad > {s.max_angle}"
                elif geometric and moved > s.max_corrector_ratio * ds:
                    why = f"corrector moved {moved:.3g} > {s.max_corrector_ratio} ds"
                else:
                    data, eig = _measure(problem, corr.x, corr.p)
                    verdict, crossed = _eigen_verdict(_eigenvalues_of(last), eig, s)
                    if s.safeguards and verdict == "jump":
                        why = "eigenvalues jumped"
                    elif s.safeguards and verdict == "crossing" and ds > s.locate_ds and ds / 2 >= s.ds_min:
                        why, hold = "bracketing a zero eigenvalue", True
            if why:
                result.rejected += 1
                refused += 1
                ds /= 2
                if ds < s.ds_min:
                    result.status = f"step too small: {why}"
                    break
                continue
            refused = 0
            turned = corr.tangent[1] * tangent[1] < 0
            event = ""
            if crossed:
                event = "fold" if turned else "bifurcation"
            elif turned and eig is None:
                event = "fold"
            elif angle > s.max_angle:
                event = "sharp"  # accepted below unchecked_ds: a singular point of the path, flagged
            steps_done += 1
            data.update(step=steps_done, ds=ds, newton=corr.iterations, tangent_p=corr.tangent[1],
                        angle=angle, event=event)
            _accept(result, branch, corr, data, progress, watch)
            tangent = corr.tangent
            hold = hold and not crossed
            if corr.iterations <= s.easy_iterations and angle < s.max_angle / 2 and not hold:
                ds = min(ds * s.growth, s.ds_max)
    return _finished(result, branch, start)


def _accept(result: Result, branch: Branch, corr, data: dict, progress: Progress, watch) -> Point:
    """Add a converged point to the branch (and to the result's events if it is one) and report the step."""
    point = branch.append(corr.p, corr.x, data)
    if data.get("event"):
        result.events.append(point)
    progress.step(_note(point, branch, watch))
    return point


def _finished(result: Result, branch: Branch, start: float) -> Result:
    result.steps = len(branch) - 1
    result.seconds = time.perf_counter() - start
    return result


def natural(problem, x0: np.ndarray, p0: float, p_end: float, settings: Settings = Settings(),
            branch: Branch | None = None, label: str = "natural continuation", watch: str | None = None,
            quiet: bool = False) -> Result:
    """Step p from p0 towards p_end (first step `settings.ds`), Newton at each p from the secant prediction.

    Steps halve on failure and grow after easy convergence; a fold stops the run with status
    "step too small" (natural continuation cannot pass it: use `pseudo_arclength`).
    """
    s = settings
    branch = branch if branch is not None else Branch()
    start = time.perf_counter()
    result = Result(branch, "running")
    sign = 1.0 if p_end >= p0 else -1.0
    hold = False
    stream = io.StringIO() if quiet else None
    if len(branch) == 0:
        corr = newton(problem, x0, p0, s)
        data, _ = _measure(problem, corr.x, corr.p)
        data.update(step=0, ds=s.ds, newton=corr.iterations, event="")
        branch.append(corr.p, corr.x, data)
    ds = float(branch[-1].data.get("ds", s.ds))
    steps_done = int(branch[-1].data.get("step", len(branch) - 1))
    with Progress(s.max_steps, label, stream=stream, done=steps_done) as progress:
        while True:
            last = branch[-1]
            if sign * (last.p - p_end) >= -1e-14 * max(1.0, abs(p_end)):
                result.status = "reached end"
                break
            if steps_done >= s.max_steps:
                result.status = "max steps"
                break
            if ds < s.ds_min:
                result.status = "step too small"
                break
            p_new = last.p + sign * ds
            if sign * (p_end - p_new) <= 1e-12 * max(1.0, abs(p_end)):
                p_new = p_end
            x_last = branch.state(-1)
            guess = x_last
            if len(branch) >= 2 and branch[-2].p != last.p:
                guess = x_last + (p_new - last.p) / (last.p - branch[-2].p) * (x_last - branch.state(-2))
            try:
                corr = newton(problem, guess, p_new, s)
            except ConvergenceError:
                result.rejected += 1
                ds /= 2
                continue
            result.newton_iterations += corr.iterations
            data, eig = _measure(problem, corr.x, corr.p)
            verdict, crossed = _eigen_verdict(_eigenvalues_of(last), eig, s)
            if s.safeguards and verdict == "crossing" and ds > s.locate_ds and ds / 2 >= s.ds_min:
                result.rejected += 1
                ds /= 2
                hold = True
                continue
            hold = hold and not crossed
            steps_done += 1
            data.update(step=steps_done, ds=abs(p_new - last.p), newton=corr.iterations,
                        event="bifurcation" if crossed else "")
            _accept(result, branch, corr, data, progress, watch)
            if corr.iterations <= s.easy_iterations and not hold:
                ds = min(ds * s.growth, s.ds_max)
    return _finished(result, branch, start)
