"""Determinant shooting: an independent check of the impedance method (Section 3).

The linear Stroh system r dη/dr = G η (eq. `stroh-formulation`) is integrated by scipy's adaptive DOP853 from
r_i, starting from the solutions that satisfy the inner conditions (eq. `incremental-boundary-stroh`,
U = columns of an orthogonal matrix, S = Z^d(r_i) U), across the interface (eq. `incremental-interfacial-stroh`)
to r_o, where the remaining conditions give a square matrix whose determinant vanishes at a bifurcation.  The
columns are re-orthonormalised (QR with positive diagonal, so the determinant only changes by a positive factor)
every time a mode has grown by e², which keeps them independent at large m.

Nothing is shared with `reproduction.physics.impedance` but the Stroh matrix, the inner impedance and the bookkeeping
(index sets, the m = 1 translation): the base state comes from the foundation's `RadialState` (T_rr by its own
quadrature), the integrator is adaptive and the conditions are imposed on the solutions, not on a Riccati
variable.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import stroh
from reproduction.physics.impedance import index_sets, translation_complement, wall_states
from reproduction.physics.radial import RadialState


def _local_stroh(state: RadialState, M: float, r, layer: str, indices):
    R = state.reference_radius(r)
    lam = r / R
    trr = state.radial_stress(R)[0]
    if layer == "de":
        d, mu, gent = state.Q / r**2, 1.0, state.material.Gd
    else:
        d, mu, gent = 0.0, state.material.mu_ratio, state.material.Ge
    G = stroh.stroh_matrix(M, lam, d, trr, mu, gent)
    return stroh.restrict(G, indices)


def _integrate(state, M, Y, r_a, r_b, layer, indices, rtol, conditions):
    """Carry the solution columns Y (n, k) from r_a to r_b, orthonormalising between segments.

    Orthonormalising recombines the columns (Y -> Y R^-1); the rows of conditions already imposed on them
    (`conditions`, (c, k)) are recombined alike and returned with Y.
    """
    segments = max(1, int(np.ceil(max(M, 1.0) * abs(np.log(r_b / r_a)) / 2.0)))
    edges = np.exp(np.linspace(np.log(r_a), np.log(r_b), segments + 1))
    n, k = Y.shape
    for a, b in zip(edges[:-1], edges[1:]):
        rhs = lambda x, y: (_local_stroh(state, M, np.exp(x), layer, indices) @ y.reshape(n, k)).ravel()
        sol = solve_ivp(rhs, (np.log(a), np.log(b)), Y.ravel(), method="DOP853", rtol=rtol, atol=rtol * 1e-3)
        if not sol.success:
            raise ConvergenceError(f"shooting: DOP853 failed in the {layer} layer at r = {a:.6g}: {sol.message}")
        Y = sol.y[:, -1].reshape(n, k)
        q, rr = np.linalg.qr(Y)
        rr = rr * np.sign(np.diag(rr))[:, None]
        Y = np.linalg.solve(rr.T, Y.T).T
        conditions = np.linalg.solve(rr.T, conditions.T).T
    return Y, conditions


def shooting_determinant(state: RadialState, m: int, electrical: str = "grounded-interface", rtol: float = 1e-11):
    """Bifurcation determinant of `state` for mode m by shooting (deflated for m = 1; m >= 1)."""
    if m < 1 or int(m) != m:
        raise InputError(f"shooting: mode m = {m} must be an integer >= 1")
    kind = wall_states(state.lambda_i, state.V, state.geometry, state.material)
    de_idx, el_idx = index_sets(kind, m, electrical)
    g = state.geometry
    M = float(stroh.legendre_factor(m))
    first = de_idx if g.has_de_layer else el_idx
    k = len(first) // 2
    u_idx = list(first[:k])
    basis = translation_complement(u_idx) if m == 1 else None
    U0 = np.column_stack([np.array([1.0, np.sqrt(2.0), 0.0])[u_idx] / np.sqrt(3.0), basis]) if m == 1 else np.eye(k)
    Y = np.vstack([U0, stroh.inner_impedance(M, state.P, first) @ U0])
    conditions = np.zeros((0, k))
    if g.has_de_layer:
        Y, conditions = _integrate(state, M, Y, state.r_i, state.r_m, "de", de_idx, rtol, conditions)
        if g.has_elastic_layer and len(el_idx) < len(de_idx):
            # grounded interface: Φ^d(r_m) = 0 is a condition; the mechanical part carries on
            conditions = Y[de_idx.index(5)][None, :]
            Y = Y[[de_idx.index(i) for i in el_idx]]
    if g.has_elastic_layer:
        Y, conditions = _integrate(state, M, Y, state.r_m, state.r_o, "elastic", el_idx, rtol, conditions)
    last = el_idx if g.has_elastic_layer else de_idx
    S = Y[len(last) // 2:]
    if m == 1:
        # the translation (column 0) solves everything; its force identity makes one traction row redundant
        S_basis = translation_complement(list(last[: len(last) // 2]))
        rows = [conditions[:, 1:], S_basis.T @ S[:, 1:]]
    else:
        rows = [conditions, S]
    return float(np.linalg.det(np.vstack(rows)))
