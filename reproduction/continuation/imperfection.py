"""Imperfection sensitivity: where an imperfect path turns, against the size of the imperfection.

Near a bifurcation at P_c, a structure with an imperfection of amplitude delta in the critical mode no longer
bifurcates: on the unstable side its path turns at a limit point P_s(delta) that tends to P_c as delta -> 0
(Koiter's law),

    P_s = P_c + C |delta - eps|^q + D (delta - eps),     q = 1/2 at a transcritical point,
                                                          q = 2/3 at a symmetric (subcritical) pitchfork,

where D carries the next order and eps is the imperfection the model already has in that mode before any is
added.  A finite-element fundamental branch is not exactly spherical (the discretisation error of the
axisymmetric weight varies along the meridian), so eps is of the order of the discretisation error; at
delta ~ eps the added imperfection no longer decides which branch the path takes.  Fitting the law to the
limit points of a few runs gives the zero-imperfection threshold P_c of the discrete model, which is what
should be compared with the linear analysis, and C, which says how far the paper's delta A = 1e-5 moves the
limit point (docs/postbuckling.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reproduction.errors import ConvergenceError, InputError

EXPONENTS = {"transcritical": 0.5, "pitchfork": 2.0 / 3.0}


@dataclass(frozen=True)
class LimitPointFit:
    """P_s = P_c + C |delta - eps|^exponent + D (delta - eps), fitted to the limit points of imperfect runs."""

    P_c: float
    C: float
    eps: float
    D: float
    exponent: float
    residual: float  # largest |fit - data| / |P_c| over the runs

    def limit_point(self, delta) -> np.ndarray:
        """The fitted P_s at imperfection amplitude(s) delta (same sign convention as the data)."""
        s = np.abs(np.asarray(delta, dtype=float)) - self.eps
        return self.P_c + self.C * np.abs(s) ** self.exponent + self.D * s


def fit_limit_points(delta, P_s, kind: str = "transcritical", intrinsic: bool = True) -> LimitPointFit:
    """Least-squares fit of Koiter's law to limit points P_s of runs with imperfection amplitudes delta.

    delta: amplitudes of one sign (the side on which the path turns); only |delta| is used.  kind:
    "transcritical" (q = 1/2) or "pitchfork" (q = 2/3), known from the branches (the residual of so few runs
    does not discriminate q: fitted with the wrong one, P_c moves by some 0.2%).  intrinsic=False fixes eps = 0.
    Needs one run more than there are parameters (P_c, C, D and eps if intrinsic)."""
    if kind not in EXPONENTS:
        raise InputError(f"kind {kind!r}: expected one of {', '.join(EXPONENTS)}")
    delta, P_s = np.abs(np.asarray(delta, dtype=float)), np.asarray(P_s, dtype=float)
    if delta.shape != P_s.shape or delta.ndim != 1:
        raise InputError("delta and P_s must be one-dimensional arrays of the same length")
    n_params = 4 if intrinsic else 3
    if len(delta) < n_params + 1:
        raise InputError(f"{len(delta)} runs for {n_params} parameters: the law needs at least {n_params + 1}")
    if not (np.all(np.isfinite(delta)) and np.all(np.isfinite(P_s)) and np.all(delta > 0)):
        raise InputError("imperfection amplitudes must be non-zero and all values finite")
    if len(np.unique(delta)) != len(delta):
        raise InputError("imperfection amplitudes must be distinct")
    q = EXPONENTS[kind]

    def linear_fit(eps: float):
        s = delta - eps
        A = np.column_stack([np.ones_like(s), s**q, s])
        coef, *_ = np.linalg.lstsq(A, P_s, rcond=None)
        return coef, A @ coef - P_s

    if intrinsic:
        # P_c, C, D enter linearly: minimise over eps alone, below the smallest amplitude (where the law holds)
        from scipy.optimize import minimize_scalar

        top = delta.min()
        cost = lambda e: float(np.sum(linear_fit(e)[1] ** 2))
        grid = np.sort(top - np.geomspace(top * 1e-6, top * 10.0, 241))  # eps in (-9 top, top)
        k = int(np.argmin([cost(e) for e in grid]))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
        best = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": top * 1e-10})
        eps = float(best.x)
    else:
        eps = 0.0
    (P_c, C, D), misfit = linear_fit(eps)
    if not np.isfinite(P_c) or P_c == 0.0:
        raise ConvergenceError("the limit-point law did not fit: no finite threshold")
    return LimitPointFit(float(P_c), float(C), eps, float(D), q, float(np.max(np.abs(misfit)) / abs(P_c)))
