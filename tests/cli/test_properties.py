"""Property-based checks over random valid scenes: no NaN, boundary tractions, round trips."""


import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import walls

from reproduction.physics import radial

balloons = walls()


def admissible_stretch(geometry, material, u):
    lo, hi = radial.stretch_range(geometry, material)
    hi = min(hi, 8.0)
    return lo + (hi - lo) * (0.02 + 0.96 * u)


@settings(max_examples=60, deadline=None)
@given(balloons, st.floats(0, 1), st.floats(0, 0.8))
def test_states_are_finite_and_balanced(balloon, u, V):
    geometry, material = balloon
    V = V if geometry.has_de_layer else 0.0
    lam = admissible_stretch(geometry, material, u)
    s = radial.state_at_stretch(lam, V, geometry, material)
    R = np.linspace(geometry.R_i, geometry.R_o, 7)
    T = s.radial_stress(R)
    assert np.all(np.isfinite(T)) and np.all(np.isfinite(s.hoop_stress(R)))
    scale = 1.0 + abs(s.P)
    assert abs(T[0] + s.P) < 1e-10 * scale and abs(T[-1]) < 1e-8 * scale


@settings(max_examples=60, deadline=None)
@given(balloons, st.floats(0, 1), st.floats(0.01, 0.8))
def test_pressure_voltage_round_trip(balloon, u, V):
    geometry, material = balloon
    if not geometry.has_de_layer:
        return
    lam = admissible_stretch(geometry, material, u)
    P = radial.pressure(lam, V, geometry, material)
    # V̄ = sqrt((P_mech - P̄)/c): a rounding of P_mech moves V̄ by eps |P_mech| / (2 c V̄), large when a stiff wall
    # holds a small voltage, so the bound carries that condition number
    P_mech, c = radial.pressure_terms(lam, geometry, material)
    rounding = 1e3 * np.finfo(float).eps * float(abs(P_mech) / (2.0 * c * V))
    assert abs(radial.voltage(lam, P, geometry, material) - V) < 1e-9 * max(1.0, V) + rounding


@settings(max_examples=25, deadline=None)
@given(balloons, st.floats(0, 0.5))
def test_every_equilibrium_carries_the_load(balloon, V):
    geometry, material = balloon
    V = V if geometry.has_de_layer else 0.0
    P = radial.pressure(1.3, V, geometry, material)
    roots = radial.equilibria(P, V, geometry, material)
    assert np.any(np.abs(roots - 1.3) < 1e-9)
    assert np.all(np.abs(radial.pressure(roots, V, geometry, material) - P) < 1e-9 * (1 + abs(P)))
