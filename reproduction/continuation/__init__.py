"""Numerical continuation of F(x, p) = 0 in one parameter p, independent of any discretisation.

Three separate pieces with narrow interfaces (in the spirit of BifurcationKit.jl):

* the problem (`Problem` below): the residual F, a factorised Jacobian J = dF/dx that solves for several
  right-hand sides, dF/dp, the inner product of states (a finite-element problem does its own MPI
  reduction there), and optionally observables and the eigenvalues of J nearest to zero;
* the algorithm (`natural`, `pseudo_arclength`): predictor, corrector, step control, stopping rules;
* the detection (`Event`): test functions evaluated at every point, whose zeros are located on the path;
* the branch (`reproduction.continuation.branch.Branch`): the points as data, saved as they are found, resumable.

Pseudo-arclength (Keller; Seydel, Practical Bifurcation and Stability Analysis, ch. 4).  Unknowns (x, p) with
the metric ||(dx, dp)||^2 = w <dx, dx> + dp^2 (w = `Settings.state_weight`).  From a point (x_k, p_k) with unit
direction tau_k = (tau_x, tau_p), the predictor is (x_k, p_k) + ds tau_k (tangent predictor), the same with
tau_k the normalised secant of the last two points (secant predictor), or the point at ds on the parabola through
the last two points with the tangent tau_k at the last (quadratic predictor: third order in ds, where the others
are second order; tau_k is then the parabola's direction there).  The corrector solves

    F(x, p) = 0,    N(x, p) = w <tau_x, x - x_pred> + tau_p (p - p_pred) = 0

(the hyperplane through the prediction orthogonal to tau_k) by Newton's method on the bordered system

    [ J        F_p   ] [dx]     [F]
    [ w tau_x  tau_p ] [dp] = - [N],

solved by block elimination with one factorisation of J: J a = F and J b = F_p, then
dp = (w <tau_x, a> - N) / (tau_p - w <tau_x, b>) and dx = -a - dp b.  The tangent at the new point comes free
from the last iteration: it is proportional to (-b, 1), oriented along the previous direction.  With
`reuse_factorisation` the corrector starts from the factors of the last point instead, refactorises only where
a step with old factors lowers the residual by less than `contraction` (one that raises it is undone), and the
new point is factorised for its exact tangent; those factors serve the problem's stability count there and the
next corrector (`bordered_newton`).

Step control.  A failed corrector (no convergence in `max_iterations`, or, if set, `stall_factorisations` Newton
steps in a row that lowered the residual by less than `contraction`, a growing residual, a non-finite value)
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
an accepted step ds follows the curvature it showed: scaled so that the tangent turns by `target_angle`, by at
most `growth` either way, growing only after an easy corrector (at most `easy_iterations` factorisations) and, if
`calm_points` is set, that many points in a row met without a failed corrector (else the step doubles back to the
length whose corrector just failed, and fails there again; the other refusals say why, and the curvature sets the
step), and, while a crossing is bracketed (until it is met or the eigenvalue nearest zero turns away), only up
to `locate_ds`; up to `ds_max`.  When ds would fall below `ds_min` the run stops with status "step too small".  The
run also stops after `max_steps` points, when p leaves [p_min, p_max] (the last point, outside, is kept), or
when `stop(point)` says so.  `safeguards=False` keeps only the halving on corrector failure (the bare
algorithm, to show what the safeguards prevent).

Newton convergence: ||F|| <= atol, or ||F|| <= rtol ||F(prediction)||, or a step below stol (in the
arclength metric) with ||F|| <= 1e3 atol (the residual's rounding floor on fine meshes and large stretches), or,
for a located point only, ||F|| <= 10 atol once an iteration no longer halves it (at a bifurcation the tangent
is singular and the steps are rounding noise along the null vector: the necking under volume control).

Events (BifurcationKit's test functions).  An `Event` gives labelled scalars at each point (for the balloon the
eigenvalue of the tangent nearest zero for each Legendre mode m); they are recorded as columns "name:label".
A label whose value changes sign between two accepted points is a *crossing*, located on the path by the
Illinois method on the arclength sigma along the secant of the two points (each evaluation a corrected point
on the hyperplane orthogonal to the secant at sigma) to `Event.tol` in sigma, hence in p (|dp/dsigma| <= 1 in
this metric).  A sign change located where |value| stays large (more than `JUMP` of the bracket's) is a *jump*:
the step passed the gap between two sheets of solutions (the two halves of an imperfect bifurcation); such a step
is refused and halved like one that turned too far, so that the path stays on its sheet, and a jump is reported
only where halving would go below ds_min.  A label whose magnitude has a local minimum at a point, below
`Event.near_miss` times the largest magnitude it had on the branch, without a sign change, is a *near miss* (an
imperfect bifurcation that the path went round), located at the minimum of |value| between its two neighbours.
Every located event of one run is kept in `Result.located` and in `Event.found`, in the order met along the path
(two crossings within one step are ordered by their sigma), so that `stop` can end a run at one.  Steps aim
just past the predicted zero of a test function moving towards zero (no shorter than `locate_ds`), so that
crossings are bracketed closely.

Resuming.  After every point the branch keeps what the next step needs beyond the last two states: the step
length (after growth), whether a crossing was being bracketed, and the tangent of the last corrector (and each
point's count of failed correctors, `failures`, which `calm_points` reads).  A
resumed run therefore takes the same steps as an uninterrupted one, and `replay` reads a saved branch as a
run with other stopping rules would have produced it: the same points, cut at the first point where they stop.
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Protocol, Sequence

import numpy as np

from scipy.optimize import minimize_scalar

from reproduction.continuation.branch import Branch, Point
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


PREDICTORS = ("secant", "tangent", "quadratic")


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
    predictor: str = "secant"  # "secant", "tangent" or "quadratic"
    state_weight: float = 1.0
    # Newton corrector
    atol: float = 1e-9
    rtol: float = 1e-12  # relative to the residual at the prediction
    stol: float = 1e-11  # or: a Newton step this small (arclength metric) with a residual below 1e3 atol
    max_iterations: int = 12  # Newton iterations (factorisations) of one corrector; with reuse, 3x as many in all
    # None, or: a corrector gives up after this many Newton steps in a row (each from a fresh factorisation) that
    # lowered the residual by less than `contraction` (outside Newton's basin; worth it where a factorisation is
    # dear, as on the 3D shell, where such correctors ran to 13 factorisations before they failed)
    stall_factorisations: int | None = None
    divergence: float = 1e3  # a residual this many times the prediction's is a failure
    # reuse of the factorisation: the corrector starts from the factors of the last point and refactorises only
    # where the residual falls by less than `contraction` per iteration (chord steps cost a solve, not a
    # factorisation); the tangent at a new point is then solved with the factors of that point, which the next
    # corrector and the problem's stability count use
    reuse_factorisation: bool = False
    contraction: float = 0.25
    # step control
    easy_iterations: int = 3  # a corrector with at most this many factorisations (the point's own with reuse
    # included) lets the step grow
    growth: float = 2.0
    # after a failed corrector ds grows again only once this many points in a row had none (0: at once): fewer
    # failures where Newton's basin is narrow all along, but where correctors fail on a stretch of the path (near
    # a branch point) the held steps creep into it without end, so the 3D paths do not use it
    calm_points: int = 0
    target_angle: float = 0.15  # the next step aims at this turn of the tangent (the curvature of the last step)
    max_angle: float = 0.3  # radians between successive directions
    max_corrector_ratio: float = 0.5
    max_eigen_change: float = 1.0
    eigen_floor: float = 1e-3
    locate_ds: float = 1e-3  # a tracked zero crossing is bracketed by a step at most this long (and steps aimed
    # at the predicted zero of an event test function are no shorter)
    unchecked_ds: float = 1e-4  # steps this short are not refused for their angle or corrector distance
    safeguards: bool = True  # False: the bare algorithm (Newton failure alone halves), for comparison

    def __post_init__(self):
        if self.predictor not in PREDICTORS:
            raise InputError(f"predictor {self.predictor!r}: expected one of {', '.join(PREDICTORS)}")
        if self.direction not in (-1, 1):
            raise InputError(f"direction = {self.direction}: expected +1 or -1 (the initial sign of dp)")
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            raise InputError(f"step sizes must satisfy 0 < ds_min <= ds <= ds_max, got {self.ds_min}, {self.ds}, "
                             f"{self.ds_max}")
        if not self.p_min < self.p_max:
            raise InputError(f"parameter range [{self.p_min}, {self.p_max}] is empty")
        if min(self.max_steps, self.max_iterations, self.stall_factorisations or 1) < 1 or self.calm_points < 0:
            raise InputError(f"max_steps = {self.max_steps}, max_iterations = {self.max_iterations} and "
                             f"stall_factorisations = {self.stall_factorisations} must be >= 1, calm_points = "
                             f"{self.calm_points} >= 0")
        if not 0 < self.contraction < 1 or not self.target_angle > 0:
            raise InputError(f"contraction = {self.contraction} must lie in (0, 1) and target_angle = "
                             f"{self.target_angle} be positive")

    def to_dict(self) -> dict:
        return {k: (str(v) if isinstance(v, float) and math.isinf(v) else v) for k, v in asdict(self).items()}


#: A located sign change whose |value| stays above this fraction of the bracket's is a jump, not a zero.
JUMP = 1e-2
#: The finest arclength to which a near miss (a minimum of |f|) is located.
MINIMUM_TOL = 1e-6


@dataclass
class Located:
    """An event located on the path: a `crossing` (the test function is zero there, to the event's tolerance),
    a `jump` (it changes sign without passing zero: the corrected points on either side of the located sigma lie
    on two different sheets of solutions, as at an imperfect bifurcation whose gap the step passed), or a
    `near miss` (the smallest magnitude it reaches between two points).  `index`: the branch point the
    bracket starts from; `sigma`: the arclength from it along the bracket's secant; `turned`: tau_p changed
    sign across the bracket (the path has a limit point of p there); `data`: the problem's observables and the
    event values at the point."""

    event: str
    label: str
    kind: str
    x: np.ndarray
    p: float
    value: float
    index: int
    sigma: float
    turned: bool
    data: dict = field(default_factory=dict)


@dataclass
class Event:
    """A test function along the branch: `values(x, p)` -> {label: value}.  See the module docstring."""

    name: str
    values: Callable[[np.ndarray, float], dict]
    tol: float = 1e-8
    near_miss: float | None = None
    found: list = field(default_factory=list)

    def column(self, label) -> str:
        return f"{self.name}:{label}"

    def of(self, point: Point) -> dict[str, float]:
        """{label: value} recorded at a point (labels as text, as a saved branch reads them back)."""
        head = f"{self.name}:"
        return {k[len(head):]: float(v) for k, v in point.data.items() if k.startswith(head) and v is not None}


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
    located: list = field(default_factory=list)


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


def _converged(norm: float, r0: float, step: float, iteration: int, s: Settings, stalled: bool = False) -> bool:
    """||F|| <= max(atol, rtol ||F_pred||) (after one iteration unless already below atol), or a step below
    stol with ||F|| <= 1e3 atol (the residual has reached its rounding floor), or, where the tangent is singular
    (`stalled`: a located bifurcation, whose Newton steps are rounding noise along the null vector and so never
    shrink), a residual within 10 atol that the last iteration did not halve."""
    if norm <= s.atol:
        return True
    if iteration == 0:
        return False
    return norm <= s.rtol * r0 or (step <= s.stol and norm <= 1e3 * s.atol) or (stalled and norm <= 10 * s.atol)


@dataclass
class _Correction:
    """A converged corrector: the point, its iterations, the unit tangent there and, with reuse, the solver of
    the factorisation at that point (`factor`) and how many factorisations the iterations needed (`fresh`)."""

    x: np.ndarray
    p: float
    iterations: int
    tangent: tuple[np.ndarray, float] | None = None
    factor: LinearSolve | None = None
    fresh: int = 0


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
                    s: Settings, start: tuple[np.ndarray, float] | None = None, factor: LinearSolve | None = None,
                    tangent: bool = True) -> _Correction:
    """Correct the prediction (x, p) on the hyperplane orthogonal to `direction` through it.

    Returns the converged point and the unit tangent there, oriented like `direction`.  Without reuse
    (`s.reuse_factorisation` False) every iteration factorises, and the tangent comes from the second solve of
    the last iteration (at the last iterate but one, which quadratic convergence puts within the last, tiny
    Newton step of the solution), so a converged point costs no extra factorisation.  With reuse the first
    iteration solves with `factor` (the factors of the last point; None: factorise at once) and an iteration
    refactorises at its iterate only after one whose residual fell by less than `s.contraction`; a step with old
    factors that does not lower the residual is undone (for the nearly incompressible balloon a chord step from
    another point often raises it).  The converged point is then factorised for its exact tangent, and that
    factorisation (`factor`) serves the next corrector and the problem's stability count at the point (the
    inertia and eigenvalues of exactly the recorded state; `tangent=False`: a located point, neither wanted).
    `start`: where Newton starts (default the prediction), e.g. a nearby solution, from which the first
    iteration is a tangent step onto the hyperplane.  With `s.stall_factorisations` set the corrector gives up
    after that many Newton steps in a row (each from a fresh factorisation) that lowered the residual by less than
    `s.contraction`: the prediction lies outside Newton's basin, and a shorter step costs less than more
    factorisations (on the 3D shell each is tens of seconds; such correctors ran to 13 before failing).
    """
    tx, tp = direction
    x_pred, p_pred = np.array(x, dtype=float, copy=True), float(p)
    x, p = (x_pred.copy(), p_pred) if start is None else (np.array(start[0], dtype=float, copy=True), float(start[1]))
    reuse = s.reuse_factorisation
    r = problem.residual(x, p)
    r0 = norm = _residual_norm(problem, r)
    slope, step, fresh, refresh, stalled = None, math.inf, 0, factor is None, False
    poor = 0  # Newton steps in a row, each from a fresh factorisation, that lowered the residual too little
    on_plane = start is None  # from elsewhere, the first iteration moves onto the hyperplane (N = 0 after it)
    limit = 3 * s.max_iterations if reuse else s.max_iterations
    for it in range(limit + 1):
        if not math.isfinite(norm) or norm > s.divergence * max(r0, s.atol):
            raise ConvergenceError(f"corrector diverged near p = {p:.8g} (residual {norm:.3e} from {r0:.3e})")
        if (slope is not None or reuse) and on_plane and _converged(norm, r0, step, it, s, stalled):
            return _finish(problem, s, x, p, it, direction, slope, fresh, tangent)
        if it == limit or fresh > s.max_iterations:
            break
        chord = reuse and not refresh
        if not chord:
            factor, fresh = problem.jacobian(x, p), fresh + 1
        a, b = factor([r, problem.dF_dp(x, p)])
        if not chord:
            # the tangent at the current iterate: J tx' + F_p tp' = 0, oriented like the predictor direction
            slope = _oriented(problem, s, b, direction)
            if not reuse and on_plane and _converged(norm, r0, step, it, s, stalled):  # the prediction solves F = 0
                return _Correction(x, p, it, slope, None, fresh)
        N = s.state_weight * problem.inner(tx, x - x_pred) + tp * (p - p_pred)
        denom = tp - s.state_weight * problem.inner(tx, b)
        if denom == 0 or not math.isfinite(denom):
            raise ConvergenceError(f"corrector: singular bordered system near p = {p:.8g}")
        dp = (s.state_weight * problem.inner(tx, a) - N) / denom
        dx = -a - dp * b
        r_new = problem.residual(x + dx, p + dp)
        norm_new = _residual_norm(problem, r_new)
        if chord and not norm_new < norm:
            refresh = True  # the old factors made it worse: undo the step, refactorise
            continue
        refresh = reuse and norm_new > s.contraction * norm
        if not chord and tangent and norm > 1e3 * s.atol:  # above the rounding floor, off a located point
            poor = poor + 1 if norm_new > s.contraction * norm else 0
            if s.stall_factorisations and poor >= s.stall_factorisations:
                raise ConvergenceError(f"corrector stalled near p = {p:.8g}: {poor} Newton steps in a row each left "
                                       f"more than {s.contraction} of the residual (now {norm_new:.3e}, "
                                       f"{r0:.3e} at the prediction; {fresh} factorisations)")
        stalled = not tangent and norm_new > 0.5 * norm  # a located point: its tangent may be singular
        x, p, r, norm = x + dx, p + dp, r_new, norm_new
        step = arclength_norm(problem, s, dx, dp)
        on_plane = True
        if it == 0 and start is not None:
            r0 = norm  # the residual on the hyperplane is the reference (the start itself solved F = 0)
    raise ConvergenceError(f"corrector: no convergence in {it} iterations ({fresh} factorisations) near "
                           f"p = {p:.8g} (residual {norm:.3e} from {r0:.3e})")


def _oriented(problem, s: Settings, b: np.ndarray, orientation: tuple[np.ndarray, float]):
    """The unit tangent (-b, 1)/|.| of J b = F_p, oriented along `orientation`."""
    t = unit_vector(problem, s, -b, 1.0)
    return t if _dot(problem, s, t, orientation) >= 0 else (-t[0], -t[1])


def _finish(problem, s: Settings, x, p, iterations: int, direction, slope, fresh: int,
            tangent: bool) -> _Correction:
    """A converged corrector; with reuse (and a tangent wanted) the point factorised for its exact tangent."""
    if not s.reuse_factorisation or not tangent:
        return _Correction(x, p, iterations, slope if tangent else None, None, fresh)
    slope, factor = _factored_tangent(problem, x, p, direction, s)
    return _Correction(x, p, iterations, slope, factor, fresh)


def tangent_at(problem, x: np.ndarray, p: float, orientation: tuple[np.ndarray, float], s: Settings):
    """Unit tangent (tau_x, tau_p) of the branch at a solution, oriented along `orientation`."""
    return _factored_tangent(problem, x, p, orientation, s)[0]


def _factored_tangent(problem, x, p, orientation, s: Settings):
    """(unit tangent at a solution, the solver of the factorisation there)."""
    factor = problem.jacobian(x, p)
    (b,) = factor([problem.dF_dp(x, p)])
    return _oriented(problem, s, b, orientation), factor


# --- what is recorded at each point ---------------------------------------------------------------------
def _measure(problem, x, p, events: Sequence[Event] = ()) -> tuple[dict, np.ndarray | None]:
    data = dict(problem.observables(x, p)) if hasattr(problem, "observables") else {}
    eig = None
    if hasattr(problem, "eigenvalues"):
        eig = np.sort(np.asarray(problem.eigenvalues(x, p), dtype=float))
        data.update({f"eig{k}": float(v) for k, v in enumerate(eig)})
        eig = eig if eig.size else None  # a problem may track none
    for event in events:
        data.update({event.column(k): float(v) for k, v in event.values(x, p).items()})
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


def _approaching(old: np.ndarray | None, new: np.ndarray | None) -> bool:
    """The tracked eigenvalue nearest zero came nearer to it."""
    return old is not None and new is not None and len(old) == len(new) and np.min(np.abs(new)) < np.min(np.abs(old))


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
                     initial_direction: tuple[np.ndarray, float] | None = None,
                     events: Sequence[Event] = ()) -> Result:
    """Follow the branch through (x0, p0) (x0 a guess at p0, corrected first) by pseudo-arclength.

    A `branch` that already holds points is resumed from its last two saved states and the step state saved with
    them (x0, p0 are then ignored).  `initial_direction` (default: dp of sign `settings.direction`) orients the
    first step, e.g. along a null vector for branch switching.  `stop(point)` is asked once for each point (the
    start and each accepted one), after the events between it and the previous point were located.  `watch`
    names an observable shown in the progress line.  `events`: test functions detected and located along the
    path (module docstring).
    """
    s = settings
    branch = branch if branch is not None else Branch()
    start = time.perf_counter()
    result = Result(branch, "running")
    stream = io.StringIO() if quiet else None  # a quiet run's progress lines go nowhere
    hold = False  # no growth while a zero eigenvalue is being bracketed
    refused = 0  # consecutive refusals: after two, predict along the tangent (a poor secant at a corner)
    failures = 0  # failed correctors since the last point
    if len(branch) == 0:
        corr = newton(problem, x0, p0, s)
        orient = initial_direction or (np.zeros_like(np.asarray(x0, dtype=float)), float(s.direction))
        tangent, factor = _factored_tangent(problem, corr.x, corr.p, orient, s)
        data, _ = _measure(problem, corr.x, corr.p, events)
        data.update(step=0, ds=s.ds, newton=corr.iterations, tangent_p=tangent[1], angle=0.0, event="")
        branch.append(corr.p, corr.x, data, resume=(tangent[0], s.ds, hold))
        ds = s.ds
    else:
        last = branch[-1]
        x_last = branch.state(-1)
        saved = branch.resume_state()
        if saved is not None:  # the step state of the run that saved the branch: the same next step
            tangent_x, ds, hold = saved
            tangent = (tangent_x, float(last.data["tangent_p"]))
            # the factors of the last point, as the run that saved it had them: the same next corrector
            factor = problem.jacobian(x_last, last.p) if s.reuse_factorisation else None
        else:
            ds = float(last.data.get("ds", s.ds))
            if len(branch) >= 2:
                sec = unit_vector(problem, s, x_last - branch.state(-2), last.p - branch[-2].p)
            else:
                sec = (np.zeros_like(x_last), float(s.direction))
            tangent, factor = _factored_tangent(problem, x_last, last.p, sec, s)
    steps_done = int(branch[-1].data.get("step", len(branch) - 1))
    with Progress(s.max_steps, label, stream=stream, done=steps_done) as progress:
        while True:
            last = branch[-1]
            if not refused:  # a new point: the stopping rules (a refused step retries from the same point)
                status = _stop_status(last, s, stop) or ("step too small" if ds < s.ds_min else "")
                if status:
                    result.status = status
                    break
            x_last = branch.state(-1)
            x_pred, p_pred, direction = _predict(problem, s, branch, x_last, tangent, ds, refused)
            why, corr, crossed, eig, crossings = "", None, 0, None, []
            try:
                corr = bordered_newton(problem, x_pred, p_pred, direction, s, factor=factor)
            except ConvergenceError as err:
                why, failures = f"corrector failed ({err})", failures + 1
            if corr is not None:
                factor = corr.factor or factor
                result.newton_iterations += corr.iterations
                angle = _angle(problem, s, tangent, corr.tangent)  # curvature seen in one step
                moved = arclength_norm(problem, s, corr.x - x_pred, corr.p - p_pred)
                geometric = s.safeguards and ds > s.unchecked_ds
                if geometric and angle > s.max_angle:
                    why = f"direction turned by {angle:.3f} rad > {s.max_angle}"
                elif geometric and moved > s.max_corrector_ratio * ds:
                    why = f"corrector moved {moved:.3g} > {s.max_corrector_ratio} ds"
                else:
                    data, eig = _measure(problem, corr.x, corr.p, events)
                    verdict, crossed = _eigen_verdict(_eigenvalues_of(last), eig, s)
                    if s.safeguards and verdict == "jump":
                        why = "eigenvalues jumped"
                    elif s.safeguards and verdict == "crossing" and ds > s.locate_ds and ds / 2 >= s.ds_min:
                        why, hold = "bracketing a zero eigenvalue", True
                    elif events:
                        data["tangent_p"] = corr.tangent[1]
                        crossings = _crossings(problem, s, last, x_last, Point(corr.p, None, data), corr.x, events,
                                               len(branch) - 1)
                        if s.safeguards and any(c.kind == "jump" for _, c in crossings) and ds / 2 >= s.ds_min:
                            why = "a test function jumped: the step passed between two sheets of solutions"
                        if crossings and s.reuse_factorisation:  # locating them factorised elsewhere
                            factor = problem.jacobian(*((x_last, last.p) if why else (corr.x, corr.p)))
            if why:
                result.rejected += 1
                refused += 1
                # a line per refusal: a run that makes no points for long says why
                print(f"{label}  refused ds={ds:.3g} at {branch.parameter}={last.p:.6g}: {why}", file=progress.stream,
                      flush=True)
                ds /= 2
                if ds < s.ds_min:
                    result.status = f"step too small: {why}"
                    break
                continue
            # ds grows only once the last calm_points points came without a failed corrector (their counts are
            # on the branch, so a resumed run steps as the uninterrupted one)
            calm = s.calm_points == 0 or (failures == 0 and all(
                not branch[-k].data.get("failures") for k in range(1, min(s.calm_points, len(branch) + 1))))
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
                        angle=angle, event=event, failures=failures)
            failures = 0
            tangent = corr.tangent
            # a bracket ends with the crossing, or where the eigenvalue nearest zero turns away from it
            hold = hold and not crossed and _approaching(_eigenvalues_of(last), eig)
            ds = min(_next_step(ds, angle, corr, hold, s, calm), _aim(events, last, data, data["ds"], s))
            point = branch.append(corr.p, corr.x, data, resume=(tangent[0], ds, hold))
            if data.get("event"):
                result.events.append(point)
            located = _record(problem, s, branch, events, crossings)
            if located and s.reuse_factorisation:
                factor = problem.jacobian(corr.x, corr.p)
            result.located += located
            progress.step(_note(point, branch, watch))
    return _finished(result, branch, start)


def _predict(problem, s: Settings, branch: Branch, x_last: np.ndarray, tangent, ds: float, refused: int):
    """(x, p) predicted at arclength ds from the last point and the direction of the corrector's hyperplane.

    "tangent": along the tangent at the last point; "secant": along the secant of the last two points;
    "quadratic": on the parabola through the last two points with the tangent at the last one (Hermite), whose
    error is third order in the step (the secant's and the tangent's are second order): z(sigma) = z_k +
    sigma tau_k + sigma^2 c with c = (z_{k-1} - z_k + h tau_k)/h^2, h the chord to the previous point; the
    hyperplane is orthogonal to the parabola's direction there.  After two refusals in a row the tangent is used
    (at a corner the last two points say little about the next)."""
    last = branch[-1]
    if s.predictor == "tangent" or len(branch) < 2 or refused >= 2:
        return x_last + ds * tangent[0], last.p + ds * tangent[1], tangent
    dx, dp = branch.state(-2) - x_last, branch[-2].p - last.p
    if s.predictor == "secant":
        direction = unit_vector(problem, s, -dx, -dp)
        return x_last + ds * direction[0], last.p + ds * direction[1], direction
    h = arclength_norm(problem, s, dx, dp)
    cx, cp = (dx + h * tangent[0]) / h**2, (dp + h * tangent[1]) / h**2
    direction = unit_vector(problem, s, tangent[0] + 2 * ds * cx, tangent[1] + 2 * ds * cp)
    return x_last + ds * tangent[0] + ds**2 * cx, last.p + ds * tangent[1] + ds**2 * cp, direction


def _next_step(ds: float, angle: float, corr: _Correction, hold: bool, s: Settings, calm: bool) -> float:
    """The step after an accepted one, from the curvature it showed: ds scaled to turn the tangent by
    `target_angle` (angle/ds is the curvature), by at most `growth` either way, growing only after an easy
    corrector (at most `easy_iterations` factorisations) where the last points had no failed corrector (`calm`:
    else the step doubles back to the length that just failed, and fails there again), up to ds_max, or to
    `locate_ds` while a zero eigenvalue is bracketed (a crossing is then met by a step no longer than that, and
    an eigenvalue that turns back before zero does not freeze the steps); kept after a sharp step (a singular
    point, where the curvature of one step says nothing about the next)."""
    if angle > s.max_angle:
        return ds
    easy = (corr.fresh + 1 if s.reuse_factorisation else corr.iterations) <= s.easy_iterations
    scale = min(min(s.target_angle, s.max_angle) / max(angle, 1e-12), s.growth if easy and calm else 1.0)
    return min(max(scale, 1.0 / s.growth) * ds, max(ds, s.locate_ds) if hold else s.ds_max)


def _aim(events: Sequence[Event], last: Point, data: dict, ds: float, s: Settings) -> float:
    """The next step aimed just past the nearest predicted zero of a test function (the values extrapolated
    linearly in arclength from the last two points), and no shorter than `locate_ds`: a crossing is then
    bracketed closely, and crossings of different labels mostly fall in different steps."""
    aim = math.inf
    for event in events:
        old, new = event.of(last), event.of(Point(0.0, None, data))
        for label in set(old) & set(new):
            change = new[label] - old[label]
            if new[label] * change < 0:  # moving towards zero
                aim = min(aim, 1.2 * ds * abs(new[label] / change))
    return max(aim, s.locate_ds)


def _stop_status(point: Point, s: Settings, stop: Callable[[Point], bool] | None) -> str:
    """Why a run ends at this point under these settings and stop rule ("" if it goes on)."""
    steps = int(point.data.get("step", 0))
    return ("max steps" if steps >= s.max_steps else
            "left parameter range" if not s.p_min <= point.p <= s.p_max else
            "stopped" if stop is not None and stop(point) else "")


def replay(branch: Branch, settings: Settings, stop: Callable[[Point], bool] | None = None) -> Result | None:
    """The run with these settings and stop rule, read from a saved branch computed with the same steps
    (ds, ds_min, ds_max and the problem) but other stopping rules: the branch cut at the first point where
    these stop it (a stop rule does not change the steps), or None if none does (the run would go further).
    A branch that ended because its steps became too small ends there under any rule."""
    for k, point in enumerate(branch.points):
        status = _stop_status(point, settings, stop)
        if status:
            return _finished(Result(branch.head(k + 1), status), None, time.perf_counter())
    ended = str(branch.parameters.get("status", ""))
    if ended.startswith("step too small"):
        return _finished(Result(branch.head(len(branch)), ended), None, time.perf_counter())
    return None


# --- located events ---------------------------------------------------------------------------------------
def _crossings(problem, s: Settings, a: Point, xa, b: Point, xb, events: Sequence[Event],
               index: int) -> list[tuple[float, Located]]:
    """The sign changes of the test functions between a and b (b may still be a candidate step), located:
    [(sigma from a, Located)]."""
    out = []
    for event in events:
        va, vb = event.of(a), event.of(b)
        for label in sorted(set(va) & set(vb), key=str):
            if va[label] * vb[label] < 0:
                f = lambda x, p, label=label: _value(event, label, x, p)
                x, p, sigma, value, kind = locate_zero(problem, (xa, a.p), (xb, b.p), f, s, event.tol,
                                                       (va[label], vb[label]))
                out.append((sigma, _located(problem, event, label, kind, x, p, value, index, sigma, a, b)))
    return out


def _near_misses(problem, s: Settings, branch: Branch, events: Sequence[Event]) -> list[tuple[float, Located]]:
    """The near misses at the last point but one (z, a, b the last three points: |f| smallest at a), located
    between z and b: [(sigma from z, Located)]."""
    if len(branch) < 3:
        return []
    z, a, b = branch[-3], branch[-2], branch[-1]
    out = []
    for event in events:
        if event.near_miss is None:
            continue
        vz, va, vb = event.of(z), event.of(a), event.of(b)
        for label in sorted(set(vz) & set(va) & set(vb), key=str):
            f0, f1, f2 = vz[label], va[label], vb[label]
            scale = max(abs(event.of(pt).get(label, 0.0)) for pt in branch.points)
            if (f0 * f1 > 0 and f1 * f2 > 0 and abs(f1) < min(abs(f0), abs(f2))
                    and abs(f1) <= event.near_miss * scale):
                f = lambda x, p, label=label: _value(event, label, x, p)
                x, p, sigma, value = locate_minimum(problem, (branch.state(-3), z.p), (branch.state(-1), b.p), f,
                                                    s, event.tol)
                out.append((sigma, _located(problem, event, label, "near miss", x, p, value, len(branch) - 3,
                                            sigma, z, b)))
    return out


def _record(problem, s: Settings, branch: Branch, events: Sequence[Event],
            crossings: list[tuple[float, Located]]) -> list[Located]:
    """The events of the step just accepted, in the order met along the path (by arclength from the point two
    before the last), kept in their `Event.found`."""
    if not events:
        return []
    found = _near_misses(problem, s, branch, events)
    if crossings:
        za = (arclength_norm(problem, s, branch.state(-2) - branch.state(-3), branch[-2].p - branch[-3].p)
              if len(branch) >= 3 else 0.0)
        found += [(za + sigma, located) for sigma, located in crossings]
    found.sort(key=lambda item: item[0])
    for _, located in found:
        next(e for e in events if e.name == located.event).found.append(located)
    if found:
        problem.residual(branch.state(-1), branch[-1].p)  # the problem back at the last point
    return [located for _, located in found]


def _value(event: Event, label: str, x, p) -> float:
    values = {str(k): v for k, v in event.values(x, p).items()}
    if label not in values:
        raise ConvergenceError(f"event {event.name}: the test function {label} left the computed set near p = {p:.8g}")
    return float(values[label])


def _located(problem, event: Event, label: str, kind: str, x, p, value, index, sigma, a: Point,
             b: Point) -> Located:
    data, _ = _measure(problem, x, p, (event,))
    turned = float(a.data.get("tangent_p", 0.0)) * float(b.data.get("tangent_p", 0.0)) < 0
    return Located(event.name, label, kind, x, p, value, index, sigma, turned, data)


class _Path:
    """The branch between two solutions a and b, parametrised by the arclength sigma along their secant: the
    point at sigma is corrected on the hyperplane orthogonal to the secant there, from the chord between the
    nearest points already computed on either side (on that hyperplane too).  A long chord can start far from
    equilibrium (for a nearly incompressible solid the residual of a mixture of two states grows like
    K |grad(x_b - x_a)|^2); then Newton starts from the nearest computed point instead, its first iteration a
    tangent step onto the hyperplane."""

    def __init__(self, problem, s: Settings, a, b, f, values=None):
        self.problem, self.s, self.f = problem, s, f
        (xa, pa), (xb, pb) = a, b
        self.direction = unit_vector(problem, s, xb - xa, pb - pa)
        self.length = arclength_norm(problem, s, xb - xa, pb - pa)
        fa, fb = values if values is not None else (f(xa, pa), f(xb, pb))
        self.cache = {0.0: (xa, pa, fa), self.length: (xb, pb, fb)}

    def __call__(self, sigma: float) -> tuple[np.ndarray, float, float]:
        if sigma not in self.cache:
            left = max(t for t in self.cache if t < sigma)
            right = min(t for t in self.cache if t > sigma)
            (xl, pl, _), (xr, pr, _) = self.cache[left], self.cache[right]
            w = (sigma - left) / (right - left)
            x, p = xl + w * (xr - xl), pl + w * (pr - pl)
            try:
                corr = bordered_newton(self.problem, x, p, self.direction, self.s, tangent=False)
            except ConvergenceError:
                near = self.cache[left if w < 0.5 else right]
                corr = bordered_newton(self.problem, x, p, self.direction, self.s, start=near[:2], tangent=False)
            self.cache[sigma] = (corr.x, corr.p, self.f(corr.x, corr.p))
        return self.cache[sigma]


def locate_zero(problem, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float],
                f: Callable[[np.ndarray, float], float], s: Settings, tol: float,
                values: tuple[float, float] | None = None) -> tuple[np.ndarray, float, float, float, str]:
    """The zero of f on the path between the solutions a = (x, p) and b, f(a) f(b) < 0, by the Illinois
    method on the arclength sigma along their secant, to `tol` in sigma.  Returns (x, p, sigma, f there, kind):
    kind "crossing", or "jump" when the bracket has shrunk a thousandfold with |f| above `JUMP` of its ends' on
    both sides (no zero: two sheets of solutions meet the hyperplanes there)."""
    path = _Path(problem, s, a, b, f, values)
    lo, hi = 0.0, path.length
    f_lo, f_hi = path(lo)[2], path(hi)[2]
    scale = max(abs(f_lo), abs(f_hi))
    w_lo, w_hi, side = f_lo, f_hi, 0  # the weights of regula falsi (halved on the side that stays)
    kind = "crossing"
    for _ in range(200):
        if hi - lo <= tol:
            break
        if hi - lo < 1e-3 * path.length and min(abs(f_lo), abs(f_hi)) > JUMP * scale:
            kind = "jump"
            break
        t = (lo * w_hi - hi * w_lo) / (w_hi - w_lo)
        if not lo < t < hi:
            t = 0.5 * (lo + hi)
        try:
            f_t = path(t)[2]
        except (ConvergenceError, np.linalg.LinAlgError):
            # exactly at a bifurcation point the bordered system is singular: evaluate just beside it
            t = t + 0.01 * (hi - t if hi - t > t - lo else lo - t)
            f_t = path(t)[2]
        if f_t == 0.0:
            lo = hi = t
            break
        if f_t * f_hi < 0:
            lo, f_lo, w_lo = t, f_t, f_t
            w_hi = w_hi / 2 if side == 1 else w_hi
            side = 1
        else:
            hi, f_hi, w_hi = t, f_t, f_t
            w_lo = w_lo / 2 if side == -1 else w_lo
            side = -1
    sigma = lo if abs(f_lo) <= abs(f_hi) else hi
    x, p, value = path(sigma)
    return x, p, sigma, value, kind


def locate_minimum(problem, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float],
                   f: Callable[[np.ndarray, float], float], s: Settings,
                   tol: float) -> tuple[np.ndarray, float, float, float]:
    """The minimum of |f| on the path between the solutions a and b: bounded Brent on the arclength along their
    secant, to `tol` in sigma but no finer than MINIMUM_TOL (a minimum is resolved only to about the square root
    of the rounding of f).  Returns (x, p, sigma, f there)."""
    path = _Path(problem, s, a, b, f)
    best = minimize_scalar(lambda t: abs(path(t)[2]), bounds=(0.0, path.length), method="bounded",
                           options={"xatol": max(tol, MINIMUM_TOL)})
    x, p, value = path(float(best.x))
    return x, p, float(best.x), value


def _finished(result: Result, branch: Branch | None, start: float) -> Result:
    """Close a run: its counts and time, and (for a branch it grew) why it ended, saved with the branch."""
    result.steps = len(result.branch) - 1
    result.seconds = time.perf_counter() - start
    if branch is not None:
        branch.parameters["status"] = result.status
        if branch.path is not None:
            branch.save_table()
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
            point = branch.append(corr.p, corr.x, data)
            if data.get("event"):
                result.events.append(point)
            progress.step(_note(point, branch, watch))
            if corr.iterations <= s.easy_iterations and not hold:
                ds = min(ds * s.growth, s.ds_max)
    return _finished(result, branch, start)
