"""Leaving the fundamental branch at a bifurcation point, two ways.

(a) The paper's way (Section 5.2): break the symmetry.  The problem is rebuilt with an imperfection of
    amplitude delta A along the critical mode (for the balloon: the mesh is moved by delta A times the mode of
    the linear analysis, delta A = +-1e-5 R_o) and followed from the unloaded state; the imperfect path stays
    near the fundamental branch up to the threshold and then turns onto the bifurcated branch of the sign
    of delta A.  `imperfect_branches` runs both signs.

(b) Switching at the bifurcation point itself.  The crossing of an eigenvalue of J flagged on a branch is
    located to `tol` in arclength (Brent on the crossing eigenvalue, each evaluation a corrected point on the
    branch), the null vector phi of J there is taken from the problem (`null_vector(x, p)`, the eigenvector
    of the eigenvalue nearest zero), and a new continuation starts from (x_c + ds phi, p_c) with the corrector
    on the hyperplane orthogonal to (phi, 0).  For a simple bifurcation the bifurcated branch crosses that
    hyperplane near x_c + ds phi (for a pitchfork its tangent is (phi, 0); for a transcritical point it is
    (phi, dp) with dp != 0, still transversal), so the corrector lands on it and not on the fundamental branch,
    whose tangent is orthogonal to (phi, 0) up to O(ds).  `switch_at` runs both signs of phi.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from reproduction.branch import Branch
from reproduction.continuation import (Result, Settings, arclength_norm, bordered_newton, pseudo_arclength,
                                       unit_vector)
from reproduction.errors import ConvergenceError, InputError


@dataclass(frozen=True)
class CriticalPoint:
    """A located zero of an eigenvalue of J on a branch: state, parameter, arclength from the bracket start."""

    x: np.ndarray
    p: float
    sigma: float
    eigenvalue: float
    index: int  # which of the tracked eigenvalues (ascending) crossed


def locate_crossing(problem, branch: Branch, index: int, settings: Settings, tol: float = 1e-6) -> CriticalPoint:
    """Locate the eigenvalue zero bracketed by points index-1 and index of `branch` to `tol` in arclength."""
    if not 1 <= index < len(branch):
        raise InputError(f"locate_crossing: point {index} has no predecessor on a branch of {len(branch)} points")
    if not hasattr(problem, "eigenvalues"):
        raise InputError("locate_crossing: the problem gives no eigenvalues")
    s = settings
    x0, p0 = branch.state(index - 1), branch[index - 1].p
    x1, p1 = branch.state(index), branch[index].p
    direction = unit_vector(problem, s, x1 - x0, p1 - p0)
    length = arclength_norm(problem, s, x1 - x0, p1 - p0)
    e0 = np.sort(problem.eigenvalues(x0, p0))
    e1 = np.sort(problem.eigenvalues(x1, p1))
    changed = np.nonzero(np.sign(e0) != np.sign(e1))[0]
    if changed.size == 0:
        raise InputError(f"locate_crossing: no eigenvalue changes sign between points {index - 1} and {index}")
    k = int(changed[-1]) if e1[changed[-1]] < 0 or e0[changed[-1]] < 0 else int(changed[0])
    cache = {}

    def solve_at(sigma):
        if sigma not in cache:
            corr = bordered_newton(problem, x0 + sigma * direction[0], p0 + sigma * direction[1], direction, s)
            cache[sigma] = (corr.x, corr.p, float(np.sort(problem.eigenvalues(corr.x, corr.p))[k]))
        return cache[sigma]

    cache[0.0] = (x0, p0, float(e0[k]))
    cache[length] = (x1, p1, float(e1[k]))
    sigma = brentq(lambda t: solve_at(t)[2], 0.0, length, xtol=tol)
    x, p, lam = solve_at(sigma)
    return CriticalPoint(x, p, sigma, lam, k)


def switch_at(problem, critical: CriticalPoint, settings: Settings, paths: tuple[str | None, str | None] = (None, None),
              signs: tuple[int, ...] = (1, -1), **run) -> dict[int, Result]:
    """Follow the bifurcated branch from a located critical point along +-phi (phi = problem.null_vector).

    The first step has length settings.ds (halved until its corrector converges); the corrector works on the
    hyperplane orthogonal to (phi, 0).
    Returns {sign: Result}.  `run` goes to `pseudo_arclength` (stop, label, watch, quiet); a branch saved at
    its path with the same parameters is resumed.
    """
    if not hasattr(problem, "null_vector"):
        raise InputError("switch_at: the problem gives no null vector")
    phi = np.asarray(problem.null_vector(critical.x, critical.p), dtype=float)
    phi_unit = unit_vector(problem, settings, phi, 0.0)
    parameter, parameters = run.pop("parameter", "p"), dict(run.pop("parameters", None) or {})
    label = run.pop("label", "switched branch")
    out = {}
    for sign, path in zip(signs, tuple(paths) + (None,) * (len(signs) - len(paths))):
        branch = Branch.open(path, parameter=parameter, parameters={**parameters, "sign": sign})  # resumes
        x0 = p0 = first = None  # a resumed branch goes on from its own last points
        if len(branch) == 0:
            direction = (sign * phi_unit[0], 0.0)
            ds = settings.ds
            while True:  # the first step off the point, halved until the corrector converges
                try:
                    corr = bordered_newton(problem, critical.x + ds * direction[0], critical.p, direction, settings)
                    break
                except ConvergenceError:
                    ds /= 2
                    if ds < settings.ds_min:
                        raise
            x0, p0 = corr.x, corr.p
            first = unit_vector(problem, settings, corr.x - critical.x, corr.p - critical.p)
        out[sign] = pseudo_arclength(problem, x0, p0, settings, branch=branch,
                                     initial_direction=first, label=f"{label} {'+' if sign > 0 else '-'}phi", **run)
    return out


def imperfect_branches(make_problem: Callable[[float], object], x0: Callable[[object], np.ndarray], p0: float,
                       settings: Settings, amplitudes=(1e-5, -1e-5), paths=None, **run) -> dict[float, Result]:
    """The paper's way: for each imperfection amplitude delta A, build the perturbed problem and follow it
    from (x0(problem), p0).  Returns {delta A: Result}."""
    out = {}
    paths = paths or [None] * len(amplitudes)
    parameter, parameters = run.pop("parameter", "p"), run.pop("parameters", None)
    for delta, path in zip(amplitudes, paths):
        problem = make_problem(delta)
        branch = Branch.open(path, parameter=parameter, parameters=parameters)
        out[delta] = pseudo_arclength(problem, x0(problem), p0, settings, branch=branch, **run)
    return out
