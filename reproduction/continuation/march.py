"""The march: natural continuation of a batch of members (roots, or one solution of a small system) in a
parameter p from p0 to p1, with steps chosen by the predictor's miss.

The caller supplies one step, `trial(p, p_new, live, expected) -> Trial`: predict and correct every live member
at p_new (vectorised over them) and say for each whether its corrector converged and how far the corrected point
lies from the predicted one (the miss).  The march owns everything else:

* the walk: from p0 to p1, visiting the values `at` between them exactly (a step within a hair of the next stop
  lands on it);
* the step rule (`bend_step`): the miss of a predictor of order one grows like the step squared, so the next
  step is the one that would miss by `bend` (with a margin of 0.9), at most twice the last; `expected` passed to
  `trial` is the miss that rule predicts for the step tried;
* refusal and retry: a step where a corrector fails is tried again `shrink` times as long; one where a member
  misses by more than `accept * bend` again by the step rule (at least a fifth of the step);
* the minimum step: a member that still fails or misses at `ds_min` cannot be continued: it is handed to
  `lost(member, p)` (a turn where two roots meet, located by the caller; by default a ConvergenceError), and the
  others go on from a step `shrink * ds`.

Step sizes are fractions of the range |p1 - p0|.  The implicit-function predictor and the corrector (secant
iterations on many scalar roots, Newton on an augmented system) are the callers': `boundaries.trace.follow_roots`,
`boundaries.codim2.codim2_curve`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterable

import numpy as np

from reproduction.errors import ConvergenceError, InputError

__all__ = ["MarchSettings", "Marched", "Trial", "bend_step", "march"]

#: A step refused for its miss is tried again at least this fraction as long.
MIN_RETRY = 0.2
#: The step rule's margin below the step that would miss by exactly `bend`, and its largest growth.
MARGIN, GROWTH = 0.9, 2.0
#: The miss a step rule reads is floored at this fraction of `bend` (an exact predictor does not grow the step
#: without bound).
MISS_FLOOR = 1e-3


@dataclass(frozen=True)
class MarchSettings:
    """The settings of a march: the predictor miss aimed at (`bend`), the largest one accepted (`accept` times
    it), and the step sizes as fractions of the range: the first (`ds`), the smallest (`ds_min`), the largest
    (`ds_max`); `shrink`: the factor of a step whose corrector failed (and of `ds` after a member is lost)."""

    bend: float = 5e-4
    accept: float = 8.0
    ds: float = 1.0 / 16.0
    ds_min: float = 1e-6
    ds_max: float = 0.25
    shrink: float = 0.25

    def __post_init__(self) -> None:
        if not (self.bend > 0 and self.accept >= 1):
            raise InputError(f"march: bend = {self.bend} must be positive and accept = {self.accept} >= 1")
        if not 0 < self.ds_min <= self.ds <= self.ds_max <= 1:
            raise InputError(f"march: steps must satisfy 0 < ds_min <= ds <= ds_max <= 1 (fractions of the range), "
                             f"got {self.ds_min}, {self.ds}, {self.ds_max}")
        if not 0 < self.shrink < 1:
            raise InputError(f"march: shrink = {self.shrink} must lie in (0, 1)")


@dataclass
class Trial:
    """One step tried for the live members: `ok[j]` whether member live[j]'s corrector converged, `miss[j]` the
    distance of its corrected point from the predicted one, and `adopt()`, which takes the step (the caller keeps
    the corrected points) and returns the members that end there (e.g. a root that left the path)."""

    ok: np.ndarray
    miss: np.ndarray
    adopt: Callable[[], Iterable[int]]


@dataclass
class Marched:
    """What a march did: the values of p it reached (p0 first), its refused steps and the members lost."""

    p: list
    refused: int = 0
    lost: list = field(default_factory=list)      # (member, p) that could not be continued


def bend_step(step: float, miss: float, bend: float) -> float:
    """The step after one of length `step` whose predictor missed by `miss`: the miss grows like the step squared,
    so the step that would miss by `bend` (times MARGIN), at most GROWTH times the last (`miss` floored at
    MISS_FLOOR * bend)."""
    return step * min(GROWTH, MARGIN * math.sqrt(bend / max(miss, MISS_FLOOR * bend)))


def _stops(p0: float, p1: float, at) -> list[float]:
    """The values to visit in marching order: those of `at` after p0 up to p1, and p1."""
    sense = math.copysign(1.0, p1 - p0)
    return sorted({float(a) for a in at if sense * (a - p0) > 0 and sense * (p1 - a) >= 0} | {float(p1)},
                  key=lambda a: sense * a)


def _cannot_continue(member: int, p: float) -> None:
    raise ConvergenceError(f"march: member {member} cannot be continued at p = {p:.10g}")


def march(trial: Callable[[float, float, np.ndarray, float], Trial], p0: float, p1: float, live,
          at=(), settings: MarchSettings | None = None,
          lost: Callable[[int, float], None] | None = None) -> Marched:
    """March the members marked in `live` (a boolean array) from p0 to p1, visiting `at` exactly (module
    docstring): `trial(p, p_new, members, expected)` tries one step for the live members (indices, ascending;
    `expected`: the miss the step rule predicts); `lost(member, p)` is called for a member that cannot be
    continued at the minimum step (default: ConvergenceError).  Stops at p1 or when no member is live.

    Returns the values of p reached, the refused steps and the lost members (`Marched`)."""
    s = settings if settings is not None else MarchSettings()
    lost = lost if lost is not None else _cannot_continue
    live = np.array(live, bool)
    done = Marched([p0])
    span = abs(p1 - p0)
    if span == 0.0:
        return done
    sense = math.copysign(1.0, p1 - p0)
    stops = _stops(p0, p1, at)
    h, h_min, h_max = s.ds * span, s.ds_min * span, s.ds_max * span
    p, last_miss, last_step = p0, s.bend, h
    while stops and live.any():
        members = np.nonzero(live)[0]
        gap = abs(stops[0] - p)
        step = gap if h >= gap - 1e-9 * span else h          # within a hair of the stop: onto it
        p_new = stops[0] if step == gap else p + sense * step
        tried = trial(p, p_new, members, last_miss * (step / last_step) ** 2)
        miss = np.asarray(tried.miss, float)
        ok = np.asarray(tried.ok, bool) & np.isfinite(miss)
        good = ok & (miss <= s.accept * s.bend)
        if not good.all():
            done.refused += 1
            if step > h_min:
                h = step * s.shrink if not ok.all() else max(MIN_RETRY * step, bend_step(step, miss.max(), s.bend))
                continue
            for k in members[~good]:
                lost(int(k), p)
                done.lost.append((int(k), p))
            live[members[~good]] = False
            h = s.shrink * s.ds * span
            continue
        live[list(tried.adopt())] = False
        p = p_new
        done.p.append(p)
        if p == stops[0]:
            stops.pop(0)
        last_miss, last_step = max(float(miss.max()), MISS_FLOOR * s.bend), step
        h = min(h_max, bend_step(step, last_miss, s.bend))
    return done
