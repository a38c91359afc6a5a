"""Stability of the axisymmetric model's states under charge, gas and volume control (docs/incremental.md §10).

A control changes no equilibrium, only which directions count as perturbations: each one appends a scalar to
the unknowns and borders the tangent K of the model (P̄ and V̄ held, `fem/axisymmetric/model.py`):

* charge: V̄ becomes an unknown, the row says that the electrode's charge q = -dPi/dV̄ = 4 pi (R_m - R_i) Q̄ is
  the prescribed one; border b = dR/dV̄, corner Pi_VV = d²Pi/dV̄² (minus the capacitance, < 0);
* gas: P̄ becomes an unknown, L = Pi_el - P̄ (v_cav + v_res) + n ln P̄ (the Legendre transform of the isothermal
  gas energy); border -v' = -dv_cav/dw, corner -n/P̄² = -(v_cav + v_res)/P̄ (eliminating P̄ adds the rank-one gas
  stiffness (P̄/(v_cav + v_res)) v' v'^T to K);
* volume: P̄ is the multiplier of v_cav(w) = v: border -v', corner 0.

With B the borders (columns) and C the corners, Haynsworth's inertia additivity gives
n_neg(bordered) = n_neg(K) + n_neg(S), S = C - B^T K^-1 B, and each appended scalar brings one negative pivot
(the electric unknowns are maximised over, a constraint pairs one negative with one positive), so the count of
unstable directions under the controls is n_unstable(P̄, V̄) + n_neg(S) - k for k borders.  With K dw/dP̄ = v'
and K dw/dV̄ = -b along the family of states, the entries of S are derivatives along the load path:
S_volume = -dv_cav/dP̄, S_gas = -(v_cav + v_res)/P̄ - dv_cav/dP̄ and S_charge = -dq/dV̄, which change sign at the
pressure maximum, at the maximum of the gas amount P̄ (v_cav + v_res) and at the voltage maximum: the limit
points of each control (`reproduction.physics.controls` for the radial solution; tests/test_fem_controls.py).

Volumes here are the model's true volumes (in R_o³); the scene's v̄_res is in units of 4 pi R_o³ / 3.
"""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from reproduction.errors import InputError

#: The controls that replace pressure (mechanical) or voltage (electrical) control in the count, and the load
#: each one frees (the border's column is dR/d(that load): the base problem's dF/dp in it).
FREED = {"Q": "V", "gas": "P", "volume": "P"}
HOLDS = tuple(FREED)
VOLUME_UNIT = 4 * math.pi / 3  # the scene's volumes and gas amounts are in units of 4 pi R_o³ / 3
_H = 0.125  # the step of the differences in V̄: exact, Pi being quadratic in V̄


def _energies_at(model, offsets) -> list[float]:
    """Pi at V̄ + each offset, the state held (V̄ restored)."""
    V0 = float(model.V.value)
    out = []
    for dV in offsets:
        model.V.value = V0 + dV
        out.append(model.energy())
    model.V.value = V0
    return out


def charge_of(model) -> float:
    """q = -dPi/dV̄ = 4 pi (R_m - R_i) Q̄ at the current state (central difference)."""
    up, down = _energies_at(model, (_H, -_H))
    return -(up - down) / (2 * _H)


def capacitance_term(model) -> float:
    """Pi_VV = d²Pi/dV̄² at the current state (second difference)."""
    up, mid, down = _energies_at(model, (_H, 0.0, -_H))
    return (up - 2 * mid + down) / _H**2


def border_column(problem, x, p, control: str) -> np.ndarray:
    """dR/ds at (x, p), s the load `control` frees: -dv_cav/dw for gas and volume, dR/dV̄ for charge."""
    problem.load(x, p)
    freed = problem.with_parameter(FREED[control])
    return freed.dF_dp(x, freed.p)


def borders(problem, x, p, holds, reservoir: float = 0.0) -> tuple[list[np.ndarray], np.ndarray]:
    """(border columns, corner matrix) of the controls `holds` at (x, p) (module docstring); `reservoir`: v̄_res
    of gas control, in units of 4 pi R_o³ / 3."""
    model = problem.model
    unknown = sorted(set(holds) - set(HOLDS))
    if unknown:
        raise InputError(f"controls {unknown}: the finite-element count knows {', '.join(HOLDS)}")
    if "gas" in holds and "volume" in holds:
        raise InputError("gas and volume control both hold the cavity: give one of them")
    if "Q" in holds and not model.has_potential:
        raise InputError("charge control needs the potential unknowns (a DE layer and a voltage)")
    columns, corners = [], []
    for hold in (h for h in HOLDS if h in holds):
        columns.append(border_column(problem, x, p, hold))
        if hold == "gas":
            P = float(model.P.value)
            if not P > 0.0:
                raise InputError(f"gas control needs a positive pressure (a gas cannot pull): P̄ = {P:.6g} here")
            corners.append(-(model.cavity_volume() + VOLUME_UNIT * reservoir) / P)
        else:
            corners.append(capacitance_term(model) if hold == "Q" else 0.0)
    return columns, np.diag(corners)


def schur_complement(problem, x, p, holds, reservoir: float = 0.0) -> np.ndarray:
    """S = C - B^T K^-1 B at (x, p), K the model's tangent (factorised here unless the problem holds it)."""
    columns, C = borders(problem, x, p, holds, reservoir)
    solutions = problem.solver_at(x, p)(columns)
    dot = lambda a, b: problem.model.comm.allreduce(float(np.dot(a, b)), op=MPI.SUM)
    return C - np.array([[dot(a, y) for y in solutions] for a in columns])


def unstable_count(problem, x, p, holds, reservoir: float = 0.0) -> int:
    """The unstable directions of the state (x, p) when the controls `holds` replace pressure and/or voltage
    control: n_unstable(P̄, V̄) + n_neg(S) - len(holds)."""
    problem.load(x, p)
    if "gas" in holds and float(problem.model.P.value) == 0.0:
        holds = tuple(h for h in holds if h != "gas")  # no gas at all: k = P̄/(v + v_res) = 0, pressure control
    if not holds:
        return problem.stability(x, p)[1]
    S = schur_complement(problem, x, p, holds, reservoir)
    n_below = problem.unstable_from_factorisation()
    return n_below + int(np.sum(np.linalg.eigvalsh((S + S.T) / 2) < 0.0)) - len(S)
