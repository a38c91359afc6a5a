"""Leaving the fundamental branch at a bifurcation point, two ways.

(a) The paper's way (Section 5.2): break the symmetry.  The problem is rebuilt with an imperfection of
    amplitude delta A along the critical mode (for the balloon: the mesh is moved by delta A times the mode of
    the linear analysis, delta A = +-1e-5 R_o) and followed from the unloaded state; the imperfect path stays
    near the fundamental branch up to the threshold and then turns onto the bifurcated branch of the sign
    of delta A.  `imperfect_branches` runs both signs.

(b) Switching at the bifurcation point itself.  The crossing of an eigenvalue of J flagged on a branch is
    located to `tol` in arclength (`events.locate_zero`: on the crossing eigenvalue, each evaluation a
    corrected point on the branch; a run with a detection `Event` locates it as it goes), the null vector phi
    of J there is taken from the problem (`null_vector(x, p)`, the eigenvector of the eigenvalue nearest zero),
    and a new continuation starts from (x_c + ds phi, p_c) with the corrector on the hyperplane orthogonal to
    (phi, 0) (`first_step`).  For a simple bifurcation the bifurcated branch crosses that hyperplane near
    x_c + ds phi (for a pitchfork its tangent is (phi, 0); for a transcritical point it is (phi, dp) with
    dp != 0, still transversal), so the corrector lands on it and not on the fundamental branch, whose tangent
    is orthogonal to (phi, 0) up to O(ds).  `switch_at` runs both signs of phi.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from reproduction.continuation.arclength import pseudo_arclength
from reproduction.continuation.branch import Branch
from reproduction.continuation.corrector import bordered_newton
from reproduction.continuation.events import locate_zero
from reproduction.continuation.problem import unit_vector
from reproduction.continuation.result import Result
from reproduction.continuation.settings import Settings
from reproduction.errors import ConvergenceError, InputError


@dataclass(frozen=True)
class BranchPoint:
    """A located zero of an eigenvalue of J on a branch: state, parameter, arclength from the bracket start."""

    x: np.ndarray
    p: float
    sigma: float
    eigenvalue: float
    index: int  # which of the tracked eigenvalues (ascending) crossed


def locate_crossing(problem, branch: Branch, index: int, settings: Settings, tol: float = 1e-6) -> BranchPoint:
    """Locate the eigenvalue zero bracketed by points index-1 and index of `branch` to `tol` in arclength."""
    if not 1 <= index < len(branch):
        raise InputError(f"locate_crossing: point {index} has no predecessor on a branch of {len(branch)} points")
    if not hasattr(problem, "eigenvalues"):
        raise InputError("locate_crossing: the problem gives no eigenvalues")
    x0, p0 = branch.state(index - 1), branch[index - 1].p
    x1, p1 = branch.state(index), branch[index].p
    e0 = np.sort(problem.eigenvalues(x0, p0))
    e1 = np.sort(problem.eigenvalues(x1, p1))
    changed = np.nonzero(np.sign(e0) != np.sign(e1))[0]
    if changed.size == 0:
        raise InputError(f"locate_crossing: no eigenvalue changes sign between points {index - 1} and {index}")
    k = int(changed[-1]) if e1[changed[-1]] < 0 or e0[changed[-1]] < 0 else int(changed[0])
    x, p, sigma, lam, _ = locate_zero(problem, (x0, p0), (x1, p1),
                                   lambda x, p: float(np.sort(problem.eigenvalues(x, p))[k]), settings, tol,
                                   (float(e0[k]), float(e1[k])))
    return BranchPoint(x, p, sigma, lam, k)


def first_step(problem, critical: BranchPoint, sign: int, settings: Settings):
    """(x0, p0, direction) of the first point off a located branch point along sign * phi (phi =
    problem.null_vector): corrected on the hyperplane orthogonal to (phi, 0) at distance settings.ds (halved until
    the corrector converges), with the unit secant from the branch point as the direction to go on."""
    if not hasattr(problem, "null_vector"):
        raise InputError("switching: the problem gives no null vector")
    phi = np.asarray(problem.null_vector(critical.x, critical.p), dtype=float)
    phi_unit = unit_vector(problem, settings, phi, 0.0)
    direction = (sign * phi_unit[0], 0.0)
    ds = settings.ds
    while True:
        try:
            corr = bordered_newton(problem, critical.x + ds * direction[0], critical.p, direction, settings)
            break
        except ConvergenceError:
            ds /= 2
            if ds < settings.ds_min:
                raise
    return corr.x, corr.p, unit_vector(problem, settings, corr.x - critical.x, corr.p - critical.p)


def switch_at(problem, critical: BranchPoint, settings: Settings, branches: dict[int, Branch] | None = None,
              signs: tuple[int, ...] = (1, -1), **run) -> dict[int, Result]:
    """Follow the bifurcated branch from a located branch point along +-phi (`first_step`, then
    pseudo-arclength).  `branches`: {sign: Branch} to grow (one that already holds points is resumed from them);
    new in-memory branches by default.  Returns {sign: Result}.  `run` goes to `pseudo_arclength` (stop, label,
    watch, quiet)."""
    branches = dict(branches or {})
    label = run.pop("label", "switched branch")
    out = {}
    for sign in signs:
        branch = branches[sign] if sign in branches else Branch()
        x0 = p0 = first = None  # a resumed branch goes on from its own last points
        if len(branch) == 0:
            x0, p0, first = first_step(problem, critical, sign, settings)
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
