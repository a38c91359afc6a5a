"""The viscoelastic branches (reproduction.physics.viscous): input checks, limits of the pressure, the evolution law."""

import math

import numpy as np
import pytest

from reproduction.errors import InputError
from reproduction.physics import radial, viscous
from reproduction.scene import Geometry, Material

GEOMETRY = Geometry(td=0.9, te=0.95)
MATERIAL = Material(mu_ratio=0.7, Gd=50.0, Ge=30.0)
MODEL = viscous.Viscoelastic(de=[(2.0, 1.0), (0.5, 10.0)], coating=[(1.5, 5.0)])


@pytest.mark.parametrize("branch, words", [((-1.0, 1.0), "mu_k"), ((1.0, 0.0), "tau_k"), ((1.0, -2.0), "tau_k"),
                                           ((math.nan, 1.0), "finite"), ((1.0, math.nan), "finite"),
                                           (("a", 1.0), "number")])
def test_bad_branches_raise_one_line(branch, words):
    with pytest.raises(InputError, match=words) as caught:
        viscous.Viscoelastic(de=[branch])
    assert "\n" not in str(caught.value)


def test_branch_mapping_keys_are_checked():
    with pytest.raises(InputError, match="mu = ..., tau = ..."):
        viscous.maxwell_branches([{"mu": 1.0, "time": 2.0}])
    assert viscous.maxwell_branches([{"mu": 2, "tau": 3}]) == (viscous.MaxwellBranch(2.0, 3.0),)


def test_unrelaxed_state_gives_the_summed_moduli():
    """s = 0 (ξ = 1): every branch spring sees the total stretch, P̄ = (μ + Σμ_k) P_mech with the summed ratio."""
    grid = viscous.wall_grid(GEOMETRY, MATERIAL, MODEL, n=24)
    summed, scale = MODEL.summed(MATERIAL), MODEL.scale
    for lam in (0.8, 1.3, 2.1):
        got = viscous.state_pressure(lam, 0.1, np.zeros(grid.shape), grid)
        want = scale * radial.pressure(lam, 0.1 / math.sqrt(scale), GEOMETRY, summed, 48)
        assert abs(got - want) < 1e-11 * max(1.0, abs(want))


def test_relaxed_state_gives_the_equilibrium_moduli_and_no_rate():
    """s = ln λ (λ_e = 1): the branches carry nothing and do not evolve; the dissipation vanishes."""
    grid = viscous.wall_grid(GEOMETRY, MATERIAL, MODEL, n=24)
    lam_i = 1.7
    lam = viscous.node_values(lam_i, grid)
    s = np.broadcast_to(np.log(lam), grid.shape).copy()
    got = viscous.state_pressure(lam_i, 0.2, s, grid)
    assert abs(got - radial.pressure(lam_i, 0.2, GEOMETRY, MATERIAL, 48)) < 1e-12
    assert np.max(np.abs(viscous.evolution_rate(lam, s, grid))) < 1e-14
    assert viscous.dissipation_rate(lam_i, s, grid) < 1e-25


def test_evolution_rate_matches_the_membrane_law():
    """Neo-Hookean branch: dξ/dt = (μ_k/6η_k) (λ^2 ξ^-2 - ξ^4 λ^-4) ξ (Zhao, Koh & Suo 2011, equal-biaxial)."""
    geometry, material = Geometry(td=0.95, te=1.0), Material.neo_hookean()
    model = viscous.Viscoelastic(de=[(3.0, 2.0)])
    grid = viscous.wall_grid(geometry, material, model, n=8)
    lam = viscous.node_values(1.4, grid)
    xi = 1.1 + 0.05 * np.arange(grid.shape[1])[None, :]
    rate = viscous.evolution_rate(lam, np.log(xi), grid) * xi
    want = (lam**2 * xi**-2 - xi**4 * lam**-4) * xi / (6.0 * 2.0)
    assert np.max(np.abs(rate - want)) < 1e-14


def test_rate_slope_is_the_derivative_of_the_rate():
    grid = viscous.wall_grid(GEOMETRY, MATERIAL, MODEL, n=6)
    lam = viscous.node_values(1.9, grid)
    s = 0.1 * np.ones(grid.shape)
    d = 1e-6
    # ∂rate/∂s = -λ_e ∂rate/∂λ_e
    numeric = (viscous.evolution_rate(lam, s + d, grid) - viscous.evolution_rate(lam, s - d, grid)) / (2 * d)
    analytic = -viscous.branch_stretch(lam, s) * viscous.rate_slope(lam, s, grid)
    assert np.max(np.abs(numeric - analytic)) < 1e-7 * np.max(np.abs(analytic))


def test_dissipation_density_is_twice_eta_Dv_squared():
    grid = viscous.wall_grid(GEOMETRY, MATERIAL, MODEL, n=6)
    lam = viscous.node_values(2.0, grid)
    s = np.zeros(grid.shape)
    rate = viscous.evolution_rate(lam, s, grid)
    # D_v = diag(-2, 1, 1) ds/dt, D_v:D_v = 6 (ds/dt)^2, η = μ τ
    want = np.sum(2.0 * grid.mu * grid.tau[:, None] * 6.0 * rate**2, axis=0)
    assert np.allclose(viscous.dissipation_density(lam, s, grid), want, rtol=1e-14, atol=0.0)
    assert np.all(want >= 0.0)


def test_spring_sums_of_a_relaxed_branch_are_its_unstressed_moduli():
    lam = np.array([1.2, 1.5])
    f1b_r, f1b_t, *f2 = viscous.spring_sums(lam, np.log(lam)[None, :], np.array([2.0]), 40.0)
    assert np.allclose(f1b_r, 2.0) and np.allclose(f1b_t, 2.0)
    assert all(np.allclose(v, 0.0) for v in f2)
