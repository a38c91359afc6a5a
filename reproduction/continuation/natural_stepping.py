"""Natural continuation: F(x, p) = 0 stepped in p itself, Newton at each p from the secant prediction.  It cannot
pass a fold (use `pseudo_arclength`); it serves ramps of a load to a target value."""

from __future__ import annotations

import io
import time

import numpy as np

from reproduction.continuation.branch import Branch
from reproduction.continuation.corrector import newton
from reproduction.continuation.events import _eigen_verdict, _eigenvalues_of, _measure
from reproduction.continuation.result import Result, _finished, _note
from reproduction.continuation.settings import Settings
from reproduction.errors import ConvergenceError
from reproduction.progress import Progress


def natural(problem, x0: np.ndarray, p0: float, p_end: float, settings: Settings | None = None,
            branch: Branch | None = None, label: str = "natural continuation", watch: str | None = None,
            quiet: bool = False) -> Result:
    """Step p from p0 towards p_end (first step `settings.ds`), Newton at each p from the secant prediction.

    Steps halve on failure and grow after easy convergence; a fold stops the run with status
    "step too small" (natural continuation cannot pass it: use `pseudo_arclength`).
    """
    s = settings if settings is not None else Settings()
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
