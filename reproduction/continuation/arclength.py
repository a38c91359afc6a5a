"""Pseudo-arclength continuation of F(x, p) = 0 (Keller; Seydel, Practical Bifurcation and Stability Analysis,
ch. 4): predictor (`_predict`), corrector (`corrector.bordered_newton`), step control, stopping rules.

From a point (x_k, p_k) with unit direction tau_k in the arclength metric (`problem`), the predictor goes a step
ds along the tangent, the secant of the last two points, or the parabola or the cubic through them; the corrector
solves F = 0 on the hyperplane through the prediction orthogonal to the predictor's direction.

Step control.  A failed corrector halves ds and retries from the last accepted point.  A converged step is still
refused, and ds halved, when (i) the tangent turned by more than `max_angle` between the last point and the new
one, (ii) the corrector moved further than `max_corrector_ratio` ds from the prediction, (iii) the tracked
eigenvalues changed too much (more than one crossed zero, or one jumped by more than `max_eigen_change` relative
to max(|lambda|, `eigen_floor`)), or (iv) a test function jumped (`events`: the step passed between two sheets
of solutions).  Together they keep a large step from landing on another branch past a sharp turning point.
Steps shorter than `unchecked_ds` escape (i) and (ii) (a large turn at that scale is a singular point of the
path; such a step is flagged "sharp").  After two refusals in a row the predictor is the tangent.  A zero
crossing of a tracked eigenvalue is bracketed by halving until the bracketing step is at most `locate_ds`, then
flagged ("fold" if tau_p changed sign, "bifurcation" otherwise; `switching.locate_crossing` refines it).  After
an accepted step the next ds is `_next_step`'s, capped so that it aims just past the predicted zero of a test
function (`events._aim`).  The run stops with status "step too small" when ds would fall below `ds_min`, after
`max_steps` points, when p leaves [p_min, p_max] (the last point, outside, is kept), or when `stop(point)` says
so.  `safeguards=False` keeps only the halving on corrector failure (the bare algorithm).
"""

from __future__ import annotations

import io
import math
import time
from typing import Callable, Sequence

import numpy as np

from reproduction.continuation.branch import Branch, Point
from reproduction.continuation.corrector import Correction, _factored_tangent, bordered_newton, newton, tangent_at
from reproduction.continuation.events import (
    Event,
    _aim,
    _approaching,
    _crossings,
    _eigen_verdict,
    _eigenvalues_of,
    _measure,
    _record,
)
from reproduction.continuation.problem import _angle, arclength_norm, unit_vector
from reproduction.continuation.result import Result, _finished, _note, _stop_status
from reproduction.continuation.settings import Settings
from reproduction.errors import ConvergenceError
from reproduction.log import get
from reproduction.progress import Progress

LOG = get(__name__)


def pseudo_arclength(problem, x0: np.ndarray, p0: float, settings: Settings | None = None,
                     branch: Branch | None = None, stop: Callable[[Point], bool] | None = None,
                     label: str = "continuation", watch: str | None = None, quiet: bool = False,
                     initial_direction: tuple[np.ndarray, float] | None = None,
                     events: Sequence[Event] = ()) -> Result:
    """Follow the branch through (x0, p0) (x0 a guess at p0, corrected first) by pseudo-arclength.

    A `branch` that already holds points is resumed from its last two saved states and the step state saved with
    them (x0, p0 are then ignored).  `settings`: default `Settings()`.  `initial_direction` (default: dp of sign
    `settings.direction`) orients the first step, e.g. along a null vector for branch switching.  `stop(point)` is
    asked once for each point (the start and each accepted one), after the events between it and the previous
    point were located.  `watch` names an observable shown in the progress line.  `events`: test functions
    detected and located along the path (`events`).
    """
    s = settings if settings is not None else Settings()
    branch = branch if branch is not None else Branch()
    start = time.perf_counter()
    result = Result(branch, "running")
    stream = io.StringIO() if quiet else None  # a quiet run's progress lines go nowhere
    hold = False  # no growth while a zero eigenvalue is being bracketed
    refused = 0  # consecutive refusals: after two, predict along the tangent (a poor secant at a corner)
    before = None  # the tangent at the last point but one (the cubic predictor)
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
            if s.predictor == "cubic" and len(branch) >= 2:  # the tangent the run that saved it had there
                before = tangent_at(problem, branch.state(-2), branch[-2].p, tangent, s)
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
    resumed_at = steps_done
    with Progress(s.max_steps, label, stream=stream, done=steps_done) as progress:
        while True:
            last = branch[-1]
            if not refused:  # a new point: the stopping rules (a refused step retries from the same point)
                status = _stop_status(last, s, stop) or ("step too small" if ds < s.ds_min else "")
                if status:
                    result.status = status
                    break
            x_last = branch.state(-1)
            x_pred, p_pred, direction = _predict(problem, s, branch, x_last, (before, tangent), ds, refused)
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
                # a line per refusal under --verbose: a run that makes no points for long says why
                if not quiet:
                    LOG.debug(f"{label}  refused ds={ds:.3g} at {branch.parameter}={last.p:.6g}: {why}")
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
            before, tangent = tangent, corr.tangent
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
        progress.summary = f"{steps_done - resumed_at} steps, {result.rejected} refused"
    return _finished(result, branch, start)


def _predict(problem, s: Settings, branch: Branch, x_last: np.ndarray, tangents, ds: float, refused: int):
    """(x, p) predicted at arclength ds from the last point and the direction of the corrector's hyperplane;
    `tangents`: the unit tangents at the last point but one (None if unknown) and at the last point.

    "tangent": along the tangent at the last point; "secant": along the secant of the last two points;
    "quadratic": on the parabola through the last two points with the tangent at the last one (Hermite), whose
    error is third order in the step (the secant's and the tangent's are second order): z(sigma) = z_k +
    sigma tau_k + sigma^2 c with c = (z_{k-1} - z_k + h tau_k)/h^2, h the chord to the previous point; the
    hyperplane is orthogonal to the parabola's direction there.  "cubic": on the cubic through the last two
    points with the tangents at both (Hermite, fourth order): z_k + sigma tau_k + a sigma^2 + b sigma^3 with
    a = 3 c + e, b = (2 c + e)/h, e = (tau_{k-1} - tau_k)/h, h here the arclength estimated from the chord and the
    turn of the tangents (as on a circle; the parabola where tau_{k-1} is unknown).  After two
    refusals in a row the tangent is used (at a corner the last two points say little about the next)."""
    before, tangent = tangents
    last = branch[-1]
    if s.predictor == "tangent" or len(branch) < 2 or refused >= 2:
        return x_last + ds * tangent[0], last.p + ds * tangent[1], tangent
    dx, dp = branch.state(-2) - x_last, branch[-2].p - last.p
    if s.predictor == "secant":
        direction = unit_vector(problem, s, -dx, -dp)
        return x_last + ds * direction[0], last.p + ds * direction[1], direction
    h = arclength_norm(problem, s, dx, dp)
    cx, cp = (dx + h * tangent[0]) / h**2, (dp + h * tangent[1]) / h**2
    if s.predictor == "cubic" and before is not None:
        turn = _angle(problem, s, before, tangent)  # the arc, not the chord: its length h turn/2 / sin(turn/2)
        h = h * (0.5 * turn / math.sin(0.5 * turn)) if turn > 1e-8 else h
        cx, cp = (dx + h * tangent[0]) / h**2, (dp + h * tangent[1]) / h**2
        ex, ep = (before[0] - tangent[0]) / h, (before[1] - tangent[1]) / h
        (ax, ap), (bx, bp) = (3 * cx + ex, 3 * cp + ep), ((2 * cx + ex) / h, (2 * cp + ep) / h)
        direction = unit_vector(problem, s, tangent[0] + 2 * ds * ax + 3 * ds**2 * bx,
                                tangent[1] + 2 * ds * ap + 3 * ds**2 * bp)
        return (x_last + ds * tangent[0] + ds**2 * ax + ds**3 * bx, last.p + ds * tangent[1] + ds**2 * ap + ds**3 * bp,
                direction)
    direction = unit_vector(problem, s, tangent[0] + 2 * ds * cx, tangent[1] + 2 * ds * cp)
    return x_last + ds * tangent[0] + ds**2 * cx, last.p + ds * tangent[1] + ds**2 * cp, direction


def _next_step(ds: float, angle: float, corr: Correction, hold: bool, s: Settings, calm: bool) -> float:
    """The step after an accepted one, from the curvature it showed (angle/ds): ds scaled so that the tangent
    turns by `target_angle`, by at most `growth` either way, and up to `ds_max`.  It grows only after an easy
    corrector (at most `easy_iterations` factorisations, the point's own with reuse included) and where the last
    `calm_points` points had no failed corrector (`calm`; else the step doubles back to the length that just
    failed, and fails there again; but where correctors fail all along a stretch of the path, near a branch
    point, held steps creep into it without end, so the default 0 does not hold them).  While a zero eigenvalue
    is bracketed (`hold`) it grows only to `locate_ds` (a crossing is then met by a step no longer than that, and
    an eigenvalue that turns back before zero does not freeze the steps).  Kept after a sharp step (a singular
    point, where the curvature of one step says nothing about the next)."""
    if angle > s.max_angle:
        return ds
    easy = (corr.fresh + 1 if s.reuse_factorisation else corr.iterations) <= s.easy_iterations
    scale = min(min(s.target_angle, s.max_angle) / max(angle, 1e-12), s.growth if easy and calm else 1.0)
    return min(max(scale, 1.0 / s.growth) * ds, max(ds, s.locate_ds) if hold else s.ds_max)
