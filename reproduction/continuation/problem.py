"""What the continuation needs from a problem F(x, p) = 0, and the arclength metric on (x, p).

The problem gives the residual F, a factorised Jacobian J = dF/dx that solves for several right-hand sides, dF/dp
and the inner product of states (a finite-element problem does its own MPI reduction there); optionally the
residual norm, observables and the eigenvalues of J nearest to zero.  The metric on (dx, dp) is

    ||(dx, dp)||^2 = w <dx, dx> + dp^2,    w = `Settings.state_weight`.
"""

from __future__ import annotations

import math
from typing import Protocol, Sequence

import numpy as np

from reproduction.continuation.settings import Settings
from reproduction.errors import ConvergenceError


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


# --- the arclength metric ----------------------------------------------------------------------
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
