"""The Stroh matrix (eq. stroh-formulation) against exact solutions and structure it must have."""

import numpy as np
import pytest

from reproduction.physics import stroh
from reproduction.physics.radial import state_at_stretch
from reproduction.scene import Geometry, Material

# pointwise base values (λ, D_r, T_rr, μ, G): DE and elastic, Gent and neo-Hookean, compressed and stretched
POINTS = [(1.3, 0.4, -0.2, 1.0, 97.2), (0.7, 0.0, 0.5, 10.0, 97.2), (2.5, 1.1, 0.3, 1.0, np.inf),
          (0.9, -0.3, -1.7, 1.0, 30.0), (1.0, 0.0, 0.0, 4.0, np.inf)]


@pytest.mark.parametrize("lam, d, trr, mu, gent", POINTS)
def test_rigid_translation_solves_the_m1_system(lam, d, trr, mu, gent):
    """U_r = c, U_θ = √2 c, the rest 0, is the translation c e_z for m = 1: G η = 0 exactly."""
    G = stroh.stroh_matrix(np.sqrt(2.0), lam, d, trr, mu, gent)
    eta = np.array([1.0, np.sqrt(2.0), 0.0, 0.0, 0.0, 0.0])
    assert np.abs(G @ eta).max() < 1e-12 * np.abs(G).max()
    # and the follower pressure exerts no traction on it
    assert np.abs(stroh.inner_impedance(np.sqrt(2.0), 0.37) @ eta[:3]).max() < 1e-15


@pytest.mark.parametrize("lam, d, trr, mu, gent", POINTS)
@pytest.mark.parametrize("m", [0, 1, 4, 30])
def test_stroh_matrix_is_hamiltonian_after_flipping_phi(lam, d, trr, mu, gent, m):
    """With E = diag(1,1,1,1,1,-1) (the conjugate pair of rΔ_r is -Φ) and J the symplectic unit,
    (EGE)^T J + J (EGE) = -J: the flux r(U_1·S̃_2 - S̃_1·U_2) of two solutions is conserved."""
    G = stroh.stroh_matrix(stroh.legendre_factor(m), lam, d, trr, mu, gent)
    E = np.diag([1.0, 1, 1, 1, 1, -1])
    J = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.eye(3), np.zeros((3, 3))]])
    Gt = E @ G @ E
    assert np.abs(Gt.T @ J + J @ Gt + J).max() < 1e-12 * np.abs(G).max()
    assert np.trace(G) == pytest.approx(-3.0, abs=1e-12)
    if d != 0.0:  # without the flip the electric block breaks the structure
        assert np.abs(G.T @ J + J @ G + J).max() > 1e-3


def test_unstressed_neo_hookean_is_linear_elasticity():
    """At λ = 1, T = 0 the mechanical block is incompressible linear elasticity, written out by hand from
    σ = μ(H + H^T) - π I in spherical coordinates (docs/incremental.md, 'check at the natural state')."""
    M = np.sqrt(20.0)
    G = stroh.stroh_matrix(M, 1.0, 0.0, 0.0, 1.0, np.inf)[np.ix_(stroh.MECHANICAL, stroh.MECHANICAL)]
    expected = np.array([[-2.0, M, 0.0, 0.0],
                         [-M, 1.0, 0.0, 1.0],
                         [12.0, -6.0 * M, 1.0, M],
                         [-6.0 * M, 4.0 * M**2 - 2.0, -M, -2.0]])
    assert np.abs(G - expected).max() < 1e-12


def test_gent_response_limits():
    f1, f2 = stroh.gent_response(np.array([1.0, 1.7]), 2.0, np.inf)
    assert np.all(f1 == 2.0) and np.all(f2 == 0.0)
    f1, f2 = stroh.gent_response(1.0, 2.0, 50.0)
    assert (f1, f2) == pytest.approx((2.0, 2.0 * 2.0 / 50.0))


def _radial_increment(geometry, material, lambda_i, V, R, h=1e-5):
    """η of the m = 0 increment d/dλ_i of the radially symmetric state at fixed V̄ and fixed material point R,
    by central differences of the foundation's solution: U_r = ∂r/∂λ_i, rΔ_r = r λ^-2 ∂D_R/∂λ_i,
    rΣ_rr = r λ^-2 ∂(λ² T_rr)/∂λ_i (nominal traction pushed forward), Φ = ∂φ/∂λ_i with φ = Q(1/r - 1/r_i)."""
    def fields(lam_i):
        s = state_at_stretch(lam_i, V, geometry, material)
        r, lam = s.current_radius(R), s.hoop_stretch(R)
        in_de = R <= geometry.R_m
        phi = np.where(in_de, s.Q * (1.0 / r - 1.0 / s.r_i), 0.0)
        return r, lam, s.nominal_displacement(R), lam**2 * s.radial_stress(R), phi, s.P
    plus, minus = fields(lambda_i + h), fields(lambda_i - h)
    r, lam, *_ = fields(lambda_i)
    dr, _, dDR, dnom, dphi, dP = ((p - q) / (2 * h) for p, q in zip(plus, minus))
    eta = np.stack([dr, r * dDR / lam**2, r * dnom / lam**2, dphi], axis=-1)
    return r, lam, eta, dP


@pytest.mark.parametrize("geometry, material, lambda_i, V", [
    (Geometry(0.9, 1.0), Material(), 1.3, 0.3),
    (Geometry(0.8, 0.9), Material(mu_ratio=10.0), 0.85, 0.2),
    (Geometry(1.0, 0.6), Material.neo_hookean(), 1.1, 0.0)])
def test_m0_increment_of_the_radial_solution_solves_the_system(geometry, material, lambda_i, V):
    """The derivative of the foundation's solution along the path solves r dη/dr = G η (m = 0 block
    (U_r, rΔ_r; rΣ_rr, Φ)) in each layer, with rΣ_rr = -2P U_r - r_i dP̄/dλ_i at r_i, Φ = 0 on both
    electrodes (fixed V̄) and rΣ_rr = 0 at r_o."""
    s = state_at_stretch(lambda_i, V, geometry, material)
    layers = []
    if geometry.has_de_layer:
        layers.append(("de", geometry.R_i, geometry.R_m, 1.0, material.Gd))
    if geometry.has_elastic_layer:
        layers.append(("elastic", geometry.R_m, geometry.R_o, material.mu_ratio, material.Ge))
    for layer, Ra, Rb, mu, gent in layers:
        R = np.linspace(Ra, Rb, 7)[1:-1]
        dR = 1e-3
        stencil = [_radial_increment(geometry, material, lambda_i, V, R + k * dR)[2] for k in (-2, -1, 1, 2)]
        r, lam, eta, dP = _radial_increment(geometry, material, lambda_i, V, R)
        deta_dR = (stencil[0] - 8 * stencil[1] + 8 * stencil[2] - stencil[3]) / (12 * dR)
        lhs = r[:, None] * lam[:, None]**2 * deta_dR      # r dη/dr with dR/dr = λ²
        d = s.Q / r**2 if layer == "de" else 0.0
        G = stroh.stroh_matrix(0.0, lam, d, s.radial_stress(R), mu, gent)[..., stroh.FULL_M0, :][..., stroh.FULL_M0]
        rhs = np.einsum("nij,nj->ni", G, eta)
        assert np.abs(lhs - rhs).max() < 1e-6 * np.abs(rhs).max()
    ends = [geometry.R_i, geometry.R_o] + ([geometry.R_m] if geometry.has_de_layer else [])
    r, lam, eta, dP = _radial_increment(geometry, material, lambda_i, V, np.array(ends))
    assert eta[0, 2] == pytest.approx(-2 * s.P * eta[0, 0] - s.r_i * dP, abs=1e-7)
    assert abs(eta[1, 2]) < 1e-7
    assert np.abs(eta[[0, -1], 3]).max() < 1e-7
