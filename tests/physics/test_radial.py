"""The radially symmetric solution (Section 2.2): limits, balances, round trips, limit points."""


import numpy as np
import pytest
from scipy.optimize import brentq

from reproduction.errors import InputError
from reproduction.physics import radial
from reproduction.scene import Geometry, Material

GENT = Material()
BILAYER = (Geometry(0.9, 0.9), Material(mu_ratio=10.0))
CASES = {
    "elastic monolayer": (Geometry(1.0, 0.7), GENT, 0.0),
    "DE monolayer": (Geometry(0.9, 1.0), GENT, 0.3),
    "bilayer": (Geometry(0.9, 0.9), Material(mu_ratio=10.0), 0.3),
    "thick bilayer neo-Hookean": (Geometry(0.5, 0.8), Material.neo_hookean(0.1), 0.2),
}


def test_thin_membrane_limit():
    """Neo-Hookean, t -> 1: P̄/(2(1-t)) -> lambda^-1 - lambda^-7, maximum at lambda = 7^(1/6)."""
    material = Material.neo_hookean()
    errors = []
    for thickness in (1e-2, 1e-3):
        g = Geometry(1.0, 1.0 - thickness)
        lam = np.array([1.1, 1.3, 1.6, 2.5])
        membrane = lam**-1 - lam**-7
        errors.append(np.max(np.abs(radial.pressure(lam, 0.0, g, material) / (2 * thickness) - membrane)))
        (peak,) = radial.pressure_limit_points(0.0, g, material)
        assert peak.kind == "maximum"
        assert peak.lambda_i == pytest.approx(7 ** (1 / 6), abs=3 * thickness)
    assert errors[1] < 2e-3
    assert errors[1] < errors[0] / 5  # the error falls like the thickness


@pytest.mark.parametrize("name", CASES)
def test_boundary_and_interface_tractions(name):
    geometry, material, V = CASES[name]
    for lam in (0.8, 1.2, 2.0):
        s = radial.state_at_stretch(lam, V, geometry, material)
        assert s.radial_stress(geometry.R_i)[0] == pytest.approx(-s.P, abs=1e-12)
        assert s.radial_stress(geometry.R_o)[0] == pytest.approx(0.0, abs=1e-10)
        if geometry.has_de_layer and geometry.has_elastic_layer:
            below, above = s.radial_stress([geometry.R_m * (1 - 1e-12), geometry.R_m * (1 + 1e-12)])
            assert below == pytest.approx(above, abs=1e-9)


def test_stress_satisfies_the_balance_equation():
    """dT_rr/dr = 2 (T_tt - T_rr)/r (eq. balance) by finite differences inside each layer."""
    geometry, material = BILAYER
    s = radial.state_at_stretch(1.4, 0.3, geometry, material)
    for R in (0.83, 0.87, 0.93, 0.98):
        h = 1e-5
        r = s.current_radius(np.array([R - h, R + h]))
        dT = np.diff(s.radial_stress(np.array([R - h, R + h])))[0] / np.diff(r)[0]
        rc = s.current_radius(R)
        assert dT == pytest.approx(2 * (s.hoop_stress(R)[0] - s.radial_stress(R)[0]) / rc, rel=1e-6)


def test_stretch_relationship_and_incompressibility():
    geometry, _ = BILAYER
    lam_m, lam_o = radial.interface_stretches(1.7, geometry)
    s = radial.state_at_stretch(1.7, 0.0, geometry, Material(mu_ratio=10.0))
    assert s.current_radius(geometry.R_m) == pytest.approx(lam_m * geometry.R_m, rel=1e-14)
    assert s.current_radius(1.0) == pytest.approx(lam_o, rel=1e-14)
    # volume of the wall is conserved
    assert s.r_o**3 - s.r_i**3 == pytest.approx(1.0 - geometry.R_i**3, rel=1e-13)


def test_voltage_from_charge_integrates_the_field():
    """V = int E_r dr over the DE layer (eq. connection), with E_r = D_r for the ideal dielectric."""
    geometry, material = BILAYER
    s = radial.state_at_stretch(1.3, 0.3, geometry, material)
    R, w = np.polynomial.legendre.leggauss(40)
    R = geometry.R_i + (R + 1) * (geometry.R_m - geometry.R_i) / 2
    w = w * (geometry.R_m - geometry.R_i) / 2
    dr_dR = s.hoop_stretch(R) ** -2
    V_phys = np.sum(w * s.true_field(R) * dr_dR)
    assert V_phys / (geometry.R_m - geometry.R_i) == pytest.approx(0.3, rel=1e-12)


@pytest.mark.parametrize("name", [n for n in CASES if CASES[n][0].has_de_layer])
def test_pressure_voltage_round_trip(name):
    geometry, material, V = CASES[name]
    for lam in (0.7, 1.05, 1.5, 3.0):
        P = radial.pressure(lam, V, geometry, material)
        assert radial.voltage(lam, P, geometry, material) == pytest.approx(V, abs=1e-10)


def test_three_equilibria_found_and_round_trip():
    geometry, material = Geometry(0.9, 1.0), GENT
    roots = radial.equilibria(0.0, 0.3, geometry, material)
    assert len(roots) == 3
    for lam in roots:
        assert radial.pressure(lam, 0.3, geometry, material) == pytest.approx(0.0, abs=1e-10)
    # between the two limit points of P̄(lambda_i) every pressure has three states
    low, high = radial.pressure_limit_points(0.3, geometry, material)
    roots = radial.equilibria(0.5 * (low.P + high.P), 0.3, geometry, material)
    assert len(roots) == 3 and roots[0] < low.lambda_i < roots[1] < high.lambda_i < roots[2]


def test_limit_points_are_located_to_1e8():
    geometry, material = BILAYER
    for point in radial.pressure_limit_points(0.3, geometry, material):
        f = lambda lam: radial.pressure(lam, 0.3, geometry, material)
        h = 1e-4
        slope_left = f(point.lambda_i - 1e-8) - f(point.lambda_i - 1e-8 - h)
        slope_right = f(point.lambda_i + 1e-8 + h) - f(point.lambda_i + 1e-8)
        assert slope_left * slope_right < 0  # the slope changes sign within 1e-8 of the point
    (vmax, vmin) = radial.voltage_limit_points(0.06, geometry, material)
    assert vmax.kind == "maximum" and vmin.kind == "minimum"
    g = lambda lam: radial.voltage(lam, 0.06, geometry, material)
    assert g(vmax.lambda_i) > max(g(vmax.lambda_i - 1e-4), g(vmax.lambda_i + 1e-4))


def test_elastic_snap_through_is_lower_for_thin_balloons():
    """Fig. 3: the snap-through pressure of a thin balloon is below that of thicker ones."""
    peaks = {te: radial.pressure_limit_points(0.0, Geometry(1.0, te), GENT)[0].P for te in (0.9, 0.7, 0.5)}
    assert peaks[0.9] < peaks[0.7] < peaks[0.5]
    assert peaks[0.9] == pytest.approx(0.13198, rel=1e-4)  # computed value, recorded to catch regressions


def test_snap_through_voltage_falls_as_pressure_rises():
    """Section 4.2.3 (Fig. 7): the critical voltage of the snap-through falls as P̄ rises."""
    geometry, material = Geometry(0.9, 0.95), Material(mu_ratio=10.0)
    V0 = radial.voltage_limit_points(0.0, geometry, material)[0].V
    V6 = radial.voltage_limit_points(0.06, geometry, material)[0].V
    assert V6 < V0


def lambda_V(td, V):
    """lambda_i^V: the inner stretch of a DE monolayer under the voltage alone (P̄ = 0)."""
    return radial.equilibria(0.0, V, Geometry(td, 1.0), GENT)[0]


def test_voltage_induced_stretch_and_the_papers_1014():
    """Section 4.2.2 states lambda_i^V = 1.014 for V̄ = 0.1 without naming t^d.

    lambda_i^V falls with t^d (thinner walls stretch less at the same V̄ = V/(R_m - R_i)): at V̄ = 0.1 it runs
    from 1.0143 at t^d = 0.3 to 1.0020 at t^d = 0.9, so the paper's value holds at the thick end of Fig. 6,
    t^d = 0.30 (to 1e-3 in lambda_i^V), and not at the t^d = 0.9 of Fig. 5 (1.0020).
    """
    tds = np.linspace(0.3, 0.95, 14)
    for V in (0.1, 0.3):
        values = np.array([lambda_V(td, V) for td in tds])
        assert np.all(np.diff(values) < 0) and np.all(values > 1)
    assert lambda_V(0.3, 0.1) == pytest.approx(1.014, abs=1e-3)
    assert lambda_V(0.9, 0.1) == pytest.approx(1.0020, abs=1e-4)      # computed value (regression)
    where = brentq(lambda td: lambda_V(td, 0.1) - 1.014, 0.25, 0.5, xtol=1e-8)
    assert where == pytest.approx(0.301, abs=5e-3)                    # computed value (regression)
    # small-voltage membrane estimate lambda - 1 ~ V̄^2/6 bounds the thin-wall values from below
    assert lambda_V(0.99, 0.1) - 1 == pytest.approx(0.1**2 / 6, rel=0.05)


def test_stretch_under_voltage_is_the_smallest_equilibrium():
    """`stretch_under_voltage` (one scan of P̄(λ_i) and Brent) is `equilibria(0, V)[0]` (the limit points first),
    to 1e-12, on monolayers and bilayers; past the voltage maximum at P̄ = 0 (0.645 at t^d = 0.3) no state of the
    Gent range is held, and it says so."""
    for geometry in (Geometry(0.3, 1.0), Geometry(0.9, 1.0), Geometry(0.9, 0.8)):
        for V in (0.05, 0.3, 0.6):  # 0.6: three states at t^d = 0.3 and 0.9, the smallest is the one
            expected = radial.equilibria(0.0, V, geometry, GENT)[0]
            assert radial.stretch_under_voltage(V, geometry, GENT) == pytest.approx(expected, abs=1e-12)
    with pytest.raises(InputError, match="no equilibrium carries"):
        radial.stretch_under_voltage(0.66, Geometry(0.3, 1.0), GENT)


def test_quadrature_converges():
    geometry, material = Geometry(0.5, 0.6), Material(mu_ratio=3.0)
    ref = radial.pressure(2.5, 0.4, geometry, material, n=200)
    assert abs(radial.pressure(2.5, 0.4, geometry, material, n=16) - ref) < 1e-8
    assert abs(radial.pressure(2.5, 0.4, geometry, material, n=48) - ref) < 1e-13


@pytest.mark.parametrize("call", [
    lambda: radial.pressure(7.5, 0.0, Geometry(0.9, 1.0), GENT),   # beyond the Gent lock
    lambda: radial.pressure(-1.0, 0.0, Geometry(0.9, 1.0), GENT),
    lambda: radial.voltage(1.2, 5.0, Geometry(0.9, 1.0), GENT),      # pressure too high for any voltage
    lambda: radial.equilibria(0.5, 0.0, Geometry(1.0, 0.99), Material.neo_hookean()),  # beyond the maximum
    lambda: radial.state_at_stretch(1.2, 0.1, Geometry(1.0, 0.9), GENT),  # voltage without a DE layer
])
def test_unreachable_or_invalid_loads_raise(call):
    with pytest.raises(InputError):
        call()
