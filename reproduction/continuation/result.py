"""A continuation run's outcome (`Result`), how a run ends, and `replay`: a saved branch read as a run with other
stopping rules would have produced it.

After every point the branch keeps what the next step needs beyond the last two states: the step length (after
growth), whether a crossing was being bracketed, and the tangent of the last corrector (and each point's count of
failed correctors, `failures`, which `Settings.calm_points` reads).  A resumed run therefore takes the same steps
as an uninterrupted one, and `replay` reads a saved branch as a run with other stopping rules: the same points,
cut at the first point where they stop.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from reproduction.continuation.branch import Branch, Point
from reproduction.continuation.settings import Settings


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


def _note(point: Point, branch: Branch, watch: str | None) -> str:
    d = point.data
    extra = f"  {watch}={d[watch]:.5g}" if watch and isinstance(d.get(watch), (int, float)) else ""
    event = f"  [{d['event']}]" if d.get("event") else ""
    return (f"{branch.parameter}={point.p:.6g}{extra}  ds={d.get('ds', math.nan):.3g}  "
            f"newton={d.get('newton', 0)}{event}")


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


def _finished(result: Result, branch: Branch | None, start: float) -> Result:
    """Close a run: its counts and time, and (for a branch it grew) why it ended, saved with the branch."""
    result.steps = len(result.branch) - 1
    result.seconds = time.perf_counter() - start
    if branch is not None:
        branch.parameters["status"] = result.status
        if branch.path is not None:
            branch.save_table()
    return result
