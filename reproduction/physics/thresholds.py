"""What Section 4 needs from the impedance solver beyond single thresholds: the first bifurcation over the modes
the paper did not search, and the necking margin of Fig. 7.  (Mode shapes:
`impedance.mode_shape`; the critical coating: `reproduction.boundaries.codim2.critical_coating`.)

Higher modes: the paper searches m = 1..11.  `first_over_more_modes` checks whether a mode beyond those bifurcates
before the threshold found with them, by searching each further mode on the part of the path between its start
and that threshold.

Necking (Fig. 7, right): along the voltage-controlled path at fixed P̄ the m = 1 bifurcation function F changes
sign at the necking thresholds; as the coating thickens the two roots (onset and end of necking) approach and
merge.  `necking_margin` is the largest F along the path (positive exactly when necking occurs: F < 0 on the stable
part of the path); it vanishes at the critical t^e, where the two roots meet.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from reproduction.physics import impedance, stability
from reproduction.scene import MORE_MODES, PAPER_GENT, PAPER_MODES, Geometry, Material


def first_over_more_modes(paths, thresholds, modes, electrical: str = "grounded-interface", scan_points: int = 9,
                          xtol: float = 1e-10, steps_per_decay: float = impedance.STEPS_PER_DECAY):
    """For each path, the first bifurcation among `modes` between the path's start and `thresholds` (the
    threshold found with fewer modes): (lambda_i, m) arrays, NaN and -1 where none of `modes` comes earlier.

    Modes are ranked on roots located to 1e-6 (all modes of a group of paths in one search,
    `stability.first_root_table`); the winner is then refined to `xtol`."""
    modes = [int(m) for m in modes]
    short = [dataclasses.replace(p, end=float(t) if np.isfinite(t) else p.end) for p, t in zip(paths, thresholds)]
    table, which = stability.marginal_sweep(short, modes, electrical, scan_points, max(xtol, 1e-6),
                                            steps_per_decay=steps_per_decay)
    lam = np.array([table[j, k] if k >= 0 else np.nan for j, k in enumerate(which)])
    which = np.array([modes[k] if k >= 0 else -1 for k in which])
    for j in np.nonzero(which >= 0)[0]:
        p = short[j]
        beyond = lam[j] + 1e-5 * np.sign(p.end - p.start)
        tight = dataclasses.replace(p, end=float(beyond))
        refined = stability.first_roots([tight], int(which[j]), electrical, 2 * scan_points + 1, xtol,
                                        steps_per_decay)[0]
        # the scan of the refinement may bracket the root a hair beyond the rough one's margin
        if np.isfinite(refined):
            lam[j] = refined
    return lam, which



@dataclass(frozen=True)
class Thresholds:
    """The first bifurcations on a batch of paths: `table` (paths, modes) of λ_i^c(m) for the modes followed along
    the whole path (NaN where a mode does not bifurcate); `in_modes` the first over those modes, `first` the first
    over them and the modes searched beyond (stability.CriticalPoint, None where nothing bifurcates; `first`
    differs from `in_modes` only where a mode beyond comes first)."""

    modes: tuple
    table: np.ndarray
    in_modes: list
    first: list


def thresholds(paths, modes=PAPER_MODES, beyond=MORE_MODES, electrical: str = "grounded-interface",
               scan_points: int = stability.SCAN_POINTS, xtol: float = 1e-10,
               steps_per_decay: float = impedance.STEPS_PER_DECAY, progress=None) -> Thresholds:
    """The marginal threshold on each path: every mode of `modes` along the whole path, then the modes `beyond`
    between the start and that threshold (`first_over_more_modes`).  `progress(m)` after each mode of `modes`."""
    modes = tuple(int(m) for m in modes)
    table, critical = stability.marginal_sweep(paths, modes, electrical, scan_points, xtol, progress, steps_per_decay)
    in_modes = [None if k < 0 else stability.critical_point(p, modes[k], table[j, k])
                for j, (p, k) in enumerate(zip(paths, critical))]
    first = list(in_modes)
    if beyond:
        ends = [p.end if c is None else c.lambda_i for p, c in zip(paths, in_modes)]
        lam, which = first_over_more_modes(paths, ends, beyond, electrical, xtol=xtol, steps_per_decay=steps_per_decay)
        first = [c if w < 0 else stability.critical_point(p, w, l) for p, c, l, w in zip(paths, in_modes, lam, which)]
    return Thresholds(modes, table, in_modes, first)


def necking_margin(te: float, td: float, mu_ratio: float, P: float, electrical: str,
                   gent: float = PAPER_GENT, samples: int = 81) -> float:
    """The largest value along the voltage-controlled path at P̄ of the m = 1 bifurcation function scaled to -1 at
    the path's start (> 0: a necking interval exists; < 0: no m = 1 bifurcation on the path)."""
    from scipy.optimize import minimize_scalar

    path = stability.loading_path(Geometry(td, te), Material(mu_ratio=mu_ratio, Gd=gent, Ge=gent), "V", P, "extension")
    F = lambda lam: impedance.bifurcation_function(path.states(np.atleast_1d(lam)), 1, electrical)
    grid = np.linspace(path.start, path.end, samples)
    values = F(grid)
    scale = -values[0]
    values = values / scale
    k = int(np.argmax(values[1:])) + 1
    best = minimize_scalar(lambda x: -F(x)[0] / scale, bounds=(grid[k - 1], grid[min(k + 1, samples - 1)]),
                           method="bounded", options={"xatol": 1e-7})
    return float(max(values[k], -best.fun))
