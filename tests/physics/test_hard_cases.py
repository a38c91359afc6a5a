"""Hard cases of the impedance method: each returns a finite root that the independent determinant
shooting (`reproduction.physics.shooting`, adaptive DOP853, rtol 1e-11) confirms, or a clear error.

Covered elsewhere, not repeated here:
* a Riccati integration through a pole of Z, and a true root 1.6e-4 from a pole crossing that a coarse scan of
  det(Z^e - Z^d) cannot tell from it: tests/test_impedance.py::test_pole_of_Z_is_passed_and_not_reported;
* m = 1 and its deflation: test_impedance.py::test_translation_stays_in_the_kernel_for_m1 and the m = 1 rows of
  test_impedance.py::CASES (shooting);
* m = 0 = the snap-through: test_stability.py::test_m0_bifurcation_is_the_snap_through;
* continuation through the fold of the snap-through: test_continuation.py::test_passes_a_fold,
  test_balloon_snap_through_folds_match_the_radial_solution.

Agreement criterion: |λ_i^c(impedance, defaults) - λ_i^c(shooting)| < 1e-6 (the impedance root at its default
16 steps per decay).  Measured: thin walls 1e-14 to 1.4e-12, m = 60 4e-9, μ^e/μ^d = 1e-2 and 1e3 2e-9, thick
t^e = 0.2 7e-8, thick DE t^d = 0.5 1e-7 (compression) and 5.2e-7 (necking at λ_i = 2.34, 1.7e-6 before the
stiffness factor of `impedance.stiffness_factor`), near locking (t^e = 0.3, G^e = 2.6) 3.3e-7 (7.5e-6 before).
"""


import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq
from strategies import walls

from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import impedance, radial, shooting, stability, stroh
from reproduction.scene import Geometry, Material

GENT = Material()
AGREE = 1e-6


def shooting_root(path, m, lam, electrical="grounded-interface", half_width=1e-5):
    """The root of the shooting determinant of mode m in [lam - half_width, lam + half_width] on the path."""
    g, mat = path.geometry, path.material

    def shot(x):
        _, V = path.loads(np.array([x]))
        return shooting.shooting_determinant(radial.state_at_stretch(x, V[0], g, mat), m, electrical)

    return brentq(shot, lam - half_width, lam + half_width, xtol=1e-13)


def assert_agrees(path, m, electrical="grounded-interface"):
    lam = stability.first_roots([path], m, electrical)[0]
    assert np.isfinite(lam), f"mode {m} has no root on {path}"
    assert min(path.start, path.end) < lam < max(path.start, path.end)
    lam_shooting = shooting_root(path, m, lam, electrical)
    assert abs(lam - lam_shooting) < AGREE, (lam, lam_shooting)
    return lam


HARD = {  # name: (geometry, material, control, fixed, side, m, electrical)
    "thin elastic t^e = 0.99": (Geometry(1.0, 0.99), GENT, "P", 0.0, "compression", 10, "grounded-interface"),
    "thin elastic t^e = 0.999": (Geometry(1.0, 0.999), GENT, "P", 0.0, "compression", 30, "grounded-interface"),
    "thin DE t^d = 0.99": (Geometry(0.99, 1.0), GENT, "P", 0.1, "compression", 10, "grounded-interface"),
    "thick elastic t^e = 0.2": (Geometry(1.0, 0.2), GENT, "P", 0.0, "compression", 2, "grounded-interface"),
    "thick DE t^d = 0.5, compression": (Geometry(0.5, 1.0), GENT, "P", 0.3, "compression", 2, "grounded-interface"),
    # inflated to λ_i = 2.34, hoop/radial stretch ratio 13: needed the stiffness factor of impedance.layer_sweep
    "thick DE t^d = 0.5, necking": (Geometry(0.5, 1.0), GENT, "P", 0.3, "extension", 1, "grounded-interface"),
    "m = 60, elastic t^e = 0.95": (Geometry(1.0, 0.95), GENT, "P", 0.0, "compression", 60, "grounded-interface"),
    "mu^e/mu^d = 1e-2": (Geometry(0.9, 0.9), Material(mu_ratio=1e-2), "P", 0.3, "compression", 5,
                         "grounded-interface"),
    "mu^e/mu^d = 1e-2, passive coating": (Geometry(0.9, 0.9), Material(mu_ratio=1e-2), "P", 0.3, "compression", 5,
                                          "passive-coating"),
    "mu^e/mu^d = 1e3": (Geometry(0.9, 0.9), Material(mu_ratio=1e3), "P", 0.3, "compression", 5,
                        "grounded-interface"),
}
SLOW = {
    "m = 60, bilayer under voltage control": (Geometry(0.9, 0.95), Material(mu_ratio=10.0), "V", 0.0, "extension",
                                              60, "grounded-interface"),
    "thick elastic t^e = 0.2, m = 9": (Geometry(1.0, 0.2), GENT, "P", 0.0, "compression", 9, "grounded-interface"),
}


@pytest.mark.parametrize("case", list(HARD) + [pytest.param(k, marks=pytest.mark.slow) for k in SLOW])
def test_hard_case_agrees_with_shooting(case):
    geometry, material, control, fixed, side, m, electrical = {**HARD, **SLOW}[case]
    assert_agrees(stability.loading_path(geometry, material, control, fixed, side), m, electrical)


def test_near_the_gent_locking_limit():
    """Thick elastic shell with G^e = 2.6: the path runs to 1e-6 (relative) of the locking stretch and the m = 2
    root lies 2.6 % of the stretch range from it, where f1 = μ/(1 - (I1-3)/G) has grown 20-fold at r_i (was
    7.5e-6 off shooting before the stiffness factor of impedance.layer_sweep).  At 1e-9 of locking the
    function stays finite; at the limit the state is refused."""
    g, mat = Geometry(1.0, 0.3), Material(Ge=2.6)
    lo, hi = radial.stretch_range(g, mat)
    path = stability.LoadingPath(g, mat, "P", 0.0, 1.0, lo + 1e-6 * (hi - lo))
    lam = assert_agrees(path, 2)
    assert (lam - lo) / (hi - lo) < 0.03
    near = path.states(np.array([lo + 1e-9 * (hi - lo)]))
    for m in (1, 2, 10, 40):
        sign, log_abs = impedance.bifurcation_terms(near, m)
        assert np.all(np.isfinite(log_abs)) and np.all(sign != 0)
    with pytest.raises(InputError, match="admissible range"):
        path.states(np.array([lo]))


def test_near_locking_in_inflation_both_methods_see_no_root():
    """DE monolayer with G^d = 5 inflated at V̄ = 0.3 to 1e-3 (relative) of its locking stretch: no mode 1-3
    bifurcates by the impedance method, and the shooting determinant keeps one sign on the same path.  Closer
    (1e-9 of locking) the impedance function is still finite; shooting there gives up with a ConvergenceError
    or a finite number, never a NaN.  (Closer than 1e-5 of locking the impedance method, its step count capped
    by impedance.MAX_STIFFNESS_FACTOR, reports an m = 3 root at 4.5e-6 of the limit that shooting cannot
    reach: not confirmed, so not asserted.)"""
    g, mat = Geometry(0.9, 1.0), Material(Gd=5.0)
    lo, hi = radial.stretch_range(g, mat)
    start = float(radial.equilibria(0.0, 0.3, g, mat)[0])
    path = stability.LoadingPath(g, mat, "P", 0.3, start, hi - 1e-3 * (hi - lo))
    grid = np.linspace(path.start, path.end, 8)
    for m in (1, 2, 3):
        assert np.isnan(stability.first_roots([path], m)[0])
        shot = [shooting.shooting_determinant(radial.state_at_stretch(x, 0.3, g, mat), m) for x in grid]
        assert len(set(np.sign(shot))) == 1
    x = hi - 1e-9 * (hi - lo)
    sign, log_abs = impedance.bifurcation_terms(path.states(np.array([x])), 2)
    assert np.isfinite(log_abs[0]) and sign[0] != 0
    try:
        assert np.isfinite(shooting.shooting_determinant(radial.state_at_stretch(x, 0.3, g, mat), 2))
    except ConvergenceError as err:
        assert "DOP853" in str(err)


@pytest.mark.parametrize("gap", [1e-3, 1e-6])
def test_voltage_just_below_the_snap_through(gap):
    """t^d = 0.9 at V̄ = V̄_snap (1 - gap), V̄_snap the voltage maximum at P̄ = 0: the pressure-free state sits
    next to the pressure maximum.  m = 0 falls on the foundation's limit point; necking (m = 1) comes just before
    it and agrees with shooting; the compression side is unaffected."""
    g = Geometry(0.9, 1.0)
    V = radial.voltage_limit_points(0.0, g, GENT)[0].V * (1.0 - gap)
    ext = stability.loading_path(g, GENT, "P", V, "extension")
    snap = radial.pressure_limit_points(V, g, GENT)[0].lambda_i
    assert snap - ext.start < 0.03
    assert stability.first_roots([ext], 0)[0] == pytest.approx(snap, abs=1e-8)
    lam1 = assert_agrees(ext, 1)
    assert ext.start < lam1 < snap
    assert_agrees(stability.loading_path(g, GENT, "P", V, "compression"), 2)


def test_above_the_snap_through_voltage_the_path_starts_on_the_stiffened_branch():
    """Above V̄_snap no moderately inflated state has P̄ = 0: the pressure-free state is the one stiffened by
    Gent locking (λ_i ≈ 7), finite and admissible for the material but beyond I_1 - 3 = 0.9 G, where the paths
    stop (stability.LOCKING_FRACTION): a loading path from it is refused, with the reason."""
    g = Geometry(0.9, 1.0)
    V = radial.voltage_limit_points(0.0, g, GENT)[0].V * 1.001
    start = radial.equilibria(0.0, V, g, GENT)[0]
    lo, hi = radial.stretch_range(g, GENT)
    assert 5.0 < start < hi
    assert abs(float(radial.pressure(start, V, g, GENT))) < 1e-10
    with pytest.raises(InputError, match="outside the stretch range"):
        stability.loading_path(g, GENT, "P", V, "compression")


# --- property-based: random valid scenes ---------------------------------------------------------------------
D = np.diag([1.0, 1.0, -1.0])

wall_cases = walls(min_ratio=0.3)


def random_state(wall, u, V):
    """A state at a fraction u of the stretch range the loading paths use (I1 - 3 <= 0.9 G)."""
    geometry, material = wall
    V = V if geometry.has_de_layer else 0.0
    capped = Material(mu_ratio=material.mu_ratio, Gd=stability.LOCKING_FRACTION * material.Gd,
                      Ge=stability.LOCKING_FRACTION * material.Ge)
    lo, hi = radial.stretch_range(geometry, capped)
    lam = lo + (min(hi, 4.0) - lo) * (0.02 + 0.96 * u)
    return impedance.wall_states(lam, V, geometry, material)


@settings(max_examples=40, deadline=None)
@given(wall_cases, st.floats(0, 1), st.floats(0, 0.6), st.integers(1, 40),
       st.sampled_from(["grounded-interface", "passive-coating"]))
def test_bifurcation_function_is_finite(wall, u, V, m, electrical):
    states = random_state(wall, u, V)
    sign, log_abs = impedance.bifurcation_terms(states, m, electrical)
    assert np.all(np.isfinite(log_abs)) and np.all(np.isin(sign, (-1.0, 1.0)))
    face = impedance.interface_matrices(states, m, electrical)
    assert np.all(np.isfinite(face.Ze)) and np.all(np.isfinite(face.Zd))


@settings(max_examples=30, deadline=None)
@given(wall_cases, st.floats(0, 1), st.floats(0.05, 0.6), st.integers(1, 30))
def test_DZ_is_symmetric_on_random_scenes(wall, u, V, m):
    """D Z symmetric, D = diag(1, 1, -1) (docs/incremental.md §8), at every node of both layers, away from the
    poles of Z (checked where |Z| < 1e6 |Z(start)| + 1e6)."""
    states = random_state(wall, u, V)
    M = np.full(1, float(stroh.legendre_factor(m)))
    indices = stroh.FULL if states.has_electric_field else stroh.MECHANICAL
    layers = []
    if states.has_de_layer:
        layers.append(("de", indices, stroh.inner_impedance(M, states.P, indices)))
    if states.has_elastic_layer:
        layers.append(("elastic", indices, np.zeros((1, len(indices) // 2, len(indices) // 2))))
    for layer, idx, Z0 in layers:
        sweep = impedance.layer_sweep(states, M, layer, idx)
        Z = impedance.impedance_trace(sweep.propagators, Z0)[0]
        assert np.all(np.isfinite(Z))
        Dk = D[: Z.shape[-1], : Z.shape[-1]] if len(idx) == 6 else np.eye(Z.shape[-1])
        DZ = Dk @ Z
        size = np.abs(Z).max(axis=(1, 2))
        regular = size < 1e6 * (1.0 + np.abs(Z0).max())
        asym = np.abs(DZ - np.swapaxes(DZ, 1, 2)).max(axis=(1, 2))
        assert np.all(asym[regular] <= 1e-6 * size[regular] + 1e-12)


@settings(max_examples=15, deadline=None)
@given(wall_cases, st.floats(0, 1), st.floats(0, 0.6), st.integers(2, 12))
@example((Geometry(0.65625, 1.0), Material(mu_ratio=1.0, Gd=math.inf, Ge=math.inf)), 0.78515625, 0.4375, 10)
def test_batch_and_single_evaluations_agree(wall, u, V, m):
    """Round trip through a batch: a state evaluated alone and inside a batch gives the same g, to rounding (each
    state has its own step count, and a batch pads the shorter integrations with exact identity steps).  Rounding,
    not 1e-12: batched and single matrix products sum in different orders, and over a long integration the
    difference grows.  Measured: 300 random cases at most 1.8e-14 relative; the case found, a neo-Hookean DE
    monolayer t^d = 0.66 stretched to lambda_i = 3.1 at V̄ = 0.44, m = 10, and its neighbours 1.5e-12 to 2.7e-12."""
    geometry, material = wall
    one = random_state(wall, u, V)
    lam = one.r_i[0] / one.R_i[0]
    V = V if geometry.has_de_layer else 0.0
    lo, hi = radial.stretch_range(geometry, material)
    batch = impedance.wall_states(np.array([lam, lo + 0.5 * (lam - lo)]), V, geometry, material)
    s1, l1 = impedance.bifurcation_terms(one, m)
    s2, l2 = impedance.bifurcation_terms(batch, m)
    assert s1[0] == s2[0]
    assert l1[0] == pytest.approx(l2[0], rel=1e-10, abs=1e-12)
