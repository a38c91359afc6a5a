"""The constitutive law and the loads shared by the axisymmetric and the 3D models (Section 5.1), as UFL.

Every function takes the full 3x3 deformation gradient F: the 3D model passes I + Grad u, the axisymmetric
model F = diag(F_2D, x_1/X_1) (`axisymmetric_gradient`, the hoop stretch on the diagonal), so that both models
evaluate one energy.  Vectors are 3-vectors (the axisymmetric model embeds its meridian-plane ones with a zero
third component).  UFL drops the products with the zero blocks, so the embedding costs nothing.

The quasi-incompressible energies of the paper (the energy densities W*^d, W*^e of Section 5.1):

    W*^d = -mu^d G^d/2 log(1 - (Ibar_1 - 3)/G^d) + K^d/2 (log J)^2 - eps J/2 E_L . C^-1 E_L,
    W*^e = -mu^e G^e/2 log(1 - (Ibar_1 - 3)/G^e) + K^e/2 (log J)^2,       Ibar_1 = J^(-2/3) I_1,

with K^s = kappa mu^s (kappa = K/mu) and eps = 1.  The follower pressure is the potential -P V_cav of the
cavity volume V_cav = -(1/3) int_{R=R_i} x . J F^-T N dS (N the outward normal of the solid, so -N points into
the cavity): d(-P V_cav)/du is the traction S^T N = -P J F^-T N of eq. nonlin_sist on a closed inner surface.
"""

from __future__ import annotations

import math

import ufl


def axisymmetric_gradient(F2, hoop):
    """F = [[F_2D, 0], [0, hoop]]: the in-plane gradient of the meridian section and the hoop stretch x_1/X_1."""
    return ufl.as_matrix([[F2[0, 0], F2[0, 1], 0], [F2[1, 0], F2[1, 1], 0], [0, 0, hoop]])


def in_plane(v):
    """A meridian-plane vector (v_1, v_2) as the 3-vector (v_1, v_2, 0)."""
    return ufl.as_vector([v[0], v[1], 0])


def isochoric_first_invariant(F):
    """Ibar_1 = J^(-2/3) tr(F^T F) (Section 5.1)."""
    return ufl.det(F) ** (-2.0 / 3.0) * ufl.tr(F.T * F)


def gent_energy(I1bar, mu, G):
    """-mu G/2 log(1 - (Ibar_1 - 3)/G) (eq. energy); mu/2 (Ibar_1 - 3) when G is infinite (neo-Hookean)."""
    if math.isinf(G):
        return mu / 2 * (I1bar - 3)
    return -mu * G / 2 * ufl.ln(1 - (I1bar - 3) / G)


def volumetric_energy(J, K):
    """K/2 (log J)^2: the penalty of volume change of the quasi-incompressible energies."""
    return K / 2 * ufl.ln(J) ** 2


def mixed_volumetric_energy(J, p, K, K_pointwise=0.0):
    """K_pointwise/2 (log J)^2 + p log J - p^2/(2 (K - K_pointwise)): stationary in p at p = (K - K_pointwise)
    log J, where it equals K/2 (log J)^2 (`volumetric_energy`).  With p an unknown field (the mixed
    displacement-pressure form) the share K - K_pointwise of the volume penalty is imposed weakly, K_pointwise at
    every point."""
    return K_pointwise / 2 * ufl.ln(J) ** 2 + p * ufl.ln(J) - p**2 / (2 * (K - K_pointwise))


def electric_energy(F, E_L):
    """-eps J/2 E_L . C^-1 E_L (eps = 1): the electric part of W*^d, E_L = -Grad phi the Lagrangian field."""
    C = F.T * F
    return -ufl.det(F) / 2 * ufl.dot(E_L, ufl.inv(C) * E_L)


def layer_energy(F, mu, G, kappa, E_L=None, p=None, kappa_pointwise=0.0):
    """W* of one layer of shear modulus mu, Gent parameter G and bulk modulus kappa mu; the electric part when
    a Lagrangian field E_L is given (the DE layer under a voltage); the volume penalty in the mixed form when a
    pressure field p is given (kappa_pointwise mu of it imposed at every point)."""
    J = ufl.det(F)
    volumetric = (volumetric_energy(J, kappa * mu) if p is None
                  else mixed_volumetric_energy(J, p, kappa * mu, kappa_pointwise * mu))
    W = gent_energy(isochoric_first_invariant(F), mu, G) + volumetric
    if E_L is not None:
        W = W + electric_energy(F, E_L)
    return W


def radial_field(X, V):
    """E_L of the radial part phi_r = V̄ (R - R_i) of the potential in the DE layer: -V̄ X/R (R = |X|, the
    voltage across the layer V = V̄ (R_m - R_i))."""
    return -V * X / ufl.sqrt(ufl.dot(X, X))


def cavity_volume_density(F, x, N):
    """-(1/3) x . (J F^-T N): the cavity volume per unit reference area of the inner surface (N the outward
    normal of the solid there); its integral is V_cav, and -P V_cav is the potential of the follower pressure."""
    cofactor = ufl.det(F) * ufl.inv(F).T
    return -(1.0 / 3.0) * ufl.dot(x, cofactor * N)
