"""Surface impedance method: symmetry, translation, poles, and agreement with determinant shooting."""

import numpy as np
import pytest
from scipy.optimize import brentq

from reproduction.errors import InputError
from reproduction.physics import impedance, modes, radial, shooting, stability, stroh
from reproduction.scene import Geometry, Material

D = np.diag([1.0, 1.0, -1.0])


def _trace(states, m, layer, indices, Z0):
    M = np.full(states.size, float(stroh.legendre_factor(m)))
    sweep = impedance.layer_sweep(states, M, layer, indices)
    return impedance.impedance_trace(sweep.propagators, Z0)


@pytest.mark.parametrize("m", [1, 3, 25])
def test_DZ_is_symmetric_along_the_integration(m):
    """D Z^d (DE layer under a field) and D Z^e (passive coating) stay symmetric, D = diag(1, 1, -1), at every
    node; Z itself is not (its electric column enters with the opposite sign)."""
    states = impedance.wall_states(1.3, 0.3, Geometry(0.8, 0.9), Material(mu_ratio=10.0))
    M = stroh.legendre_factor(m)
    for layer, Z0 in (("de", stroh.inner_impedance(np.array([M]), states.P)), ("elastic", np.zeros((1, 3, 3)))):
        Z = _trace(states, m, layer, stroh.FULL, Z0)[0]
        DZ = D @ Z
        scale = np.abs(Z).max(axis=(1, 2))
        assert np.all(np.abs(DZ - np.swapaxes(DZ, 1, 2)).max(axis=(1, 2)) <= 1e-6 * scale + 1e-14)
        if layer == "de":
            assert np.abs(Z[-1] - Z[-1].T).max() > 1e-2 * scale[-1]


def test_translation_stays_in_the_kernel_for_m1():
    states = impedance.wall_states(0.8, 0.3, Geometry(0.9, 0.95), Material(mu_ratio=10.0))
    Z = _trace(states, 1, "de", stroh.FULL, stroh.inner_impedance(np.array([np.sqrt(2.0)]), states.P))[0]
    t = np.array([1.0, np.sqrt(2.0), 0.0])
    assert np.abs(Z @ t).max() < 1e-12 * np.abs(Z).max()
    # undeflated, the m = 1 determinant vanishes identically; the deflated one does not
    face = impedance.interface_matrices(states, 1)
    A = face.Ze - face.Zd
    assert abs(np.linalg.det(A)[0]) < 1e-12 * np.abs(A).max() ** 3
    assert abs(impedance.bifurcation_function(states, 1)[0]) > 1e-3


def test_pole_of_Z_is_passed_and_not_reported():
    """td = 0.9, te = 0.95, mu = 10, V̄ = 0.3, m = 12: Z^d(r_m) has a pole at λ_i ≈ 0.60071 next to a genuine
    root at ≈ 0.60055.  The raw det(Z^e - Z^d) changes sign at both; the sign-corrected function and the
    shooting determinant only at the root."""
    g, mat = Geometry(0.9, 0.95), Material(mu_ratio=10.0)
    lams = np.linspace(0.6008, 0.6005, 16)
    states = impedance.wall_states(lams, 0.3, g, mat)
    face = impedance.interface_matrices(states, 12)
    raw = np.linalg.det(face.Ze - face.Zd)
    sign_d, sign_e = face.sign_d, face.sign_e
    corrected = impedance.bifurcation_function(states, 12)
    changes = lambda f: np.nonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0]
    assert len(changes(raw)) == 2 and len(changes(sign_d * sign_e)) == 1
    pole, root = changes(raw)
    assert list(changes(corrected)) == [root]
    shot = lambda x: shooting.shooting_determinant(radial.state_at_stretch(x, 0.3, g, mat), 12)
    assert np.sign(shot(lams[pole])) == np.sign(shot(lams[pole + 1]))
    assert np.sign(shot(lams[root])) != np.sign(shot(lams[root + 1]))


CASES = [  # (geometry, material, control, fixed, side, m, electrical)
    (Geometry(1.0, 0.5), Material(), "P", 0.0, "compression", 2, "grounded-interface"),          # elastic, thick
    (Geometry(1.0, 0.9), Material(), "P", 0.0, "compression", 5, "grounded-interface"),          # elastic, thin
    (Geometry(0.9, 1.0), Material(), "P", 0.1, "compression", 9, "grounded-interface"),          # DE, compression
    (Geometry(0.9, 1.0), Material(), "P", 0.3, "extension", 1, "grounded-interface"),            # DE, necking
    (Geometry(0.9, 0.95), Material(mu_ratio=10.0), "P", 0.3, "compression", 5, "grounded-interface"),
    (Geometry(0.9, 0.95), Material(mu_ratio=10.0), "P", 0.3, "compression", 5, "passive-coating"),
    (Geometry(0.9, 0.99), Material(), "V", 0.0, "extension", 1, "passive-coating"),              # bilayer, V-control
    (Geometry(1.0, 0.95), Material(), "P", 0.0, "compression", 14, "grounded-interface"),         # elastic, high m
    pytest.param(Geometry(0.9, 0.9), Material(mu_ratio=10.0), "P", 0.3, "compression", 20, "grounded-interface",
                 marks=pytest.mark.slow),                                                          # bilayer, high m
]


@pytest.mark.parametrize("geometry, material, control, fixed, side, m, electrical", CASES)
def test_impedance_roots_agree_with_shooting(geometry, material, control, fixed, side, m, electrical):
    path = stability.loading_path(geometry, material, control, fixed, side)
    lam = stability.first_roots([path], m, electrical)[0]
    assert np.isfinite(lam)

    def shot(x):
        P, V = path.loads(np.array([x]))
        return shooting.shooting_determinant(radial.state_at_stretch(x, V[0], geometry, material), m, electrical)

    lam_shooting = brentq(shot, lam - 1e-5, lam + 1e-5, xtol=1e-12)
    assert abs(lam - lam_shooting) < 1e-6


def test_bad_mode_and_reading_are_refused():
    states = impedance.wall_states(1.0, 0.1, Geometry(0.9, 1.0), Material())
    with pytest.raises(InputError, match="mode"):
        impedance.bifurcation_function(states, -1)
    with pytest.raises(InputError, match="electrical reading"):
        impedance.bifurcation_function(states, 2, "floating")
    with pytest.raises(InputError, match="DE layer"):
        impedance.wall_states(1.0, 0.1, Geometry(1.0, 0.5), Material())


@pytest.mark.parametrize("geometry, material, control, fixed, side, m, electrical", [CASES[0], CASES[3], CASES[5]])
def test_mode_shape_closes_the_interface_only_at_the_root(geometry, material, control, fixed, side, m, electrical):
    path = stability.loading_path(geometry, material, control, fixed, side)
    lam = stability.first_roots([path], m, electrical)[0]
    shape = modes.mode_shape(path.states(np.array([lam])), m, electrical)
    assert shape.interface_residual < 1e-9
    assert modes.mode_shape(path.states(np.array([lam * 1.01])), m, electrical).interface_residual > 1e-5
    inner = "de" if "de" in shape.r else "elastic"
    assert all(np.all(np.diff(r) > 0) for r in shape.r.values())
    assert shape.r[inner][0] == pytest.approx(path.states(np.array([lam])).r_i[0]) and shape.U_r[inner][0] > 0
    assert max(np.hypot(shape.U_r[k], shape.U_theta[k]).max() for k in shape.r) == pytest.approx(1.0)


def test_base_profiles_meet_at_the_interface_and_match_the_foundation():
    """T_rr integrated from r_i (= -P) through the DE layer and from r_o (= 0) through the coating agree at
    r_m (the foundation's pressure is the equilibrium one) and with the foundation's T_rr(R)."""
    g, mat = Geometry(0.8, 0.9), Material(mu_ratio=10.0)
    states = impedance.wall_states(np.array([0.9, 1.4]), 0.3, g, mat)
    M = np.full(2, np.sqrt(6.0))
    de = impedance.layer_sweep(states, M, "de", stroh.FULL)
    el = impedance.layer_sweep(states, M, "elastic", stroh.MECHANICAL)
    assert np.abs(de.profile[2][:, -1] - el.profile[2][:, -1]).max() < 1e-8
    for j, lam in enumerate((0.9, 1.4)):
        s = radial.state_at_stretch(lam, 0.3, g, mat)
        nodes = slice(0, 2 * de.n[j] + 1)                   # the member's own nodes (the rest pad at r_m)
        r = np.exp(de.x[j, nodes])
        assert np.abs(de.profile[2][j, nodes] - s.radial_stress(s.reference_radius(r))).max() < 1e-8


def test_blocks_of_steps_carry_z_as_the_single_steps_do():
    """`layer_impedance` composes block_length(16) = 16 RK4 steps into one Möbius map: Z(r_m) and log det U
    agree with the step-by-step sweep to 1e-12 (relative), for a stiff inflated DE layer under a field and a thick
    coating at m = 1, 7, 40; a member padded with steps of length 0 has exact identity propagators."""
    g, mat = Geometry(0.5, 0.7), Material(mu_ratio=10.0)
    states = impedance.wall_states(np.array([0.8, 1.9]), 0.3, g, mat)
    assert impedance.block_length(16) == 16 and impedance.block_length(5) == 4 and impedance.block_length(0.5) == 1
    for m in (1, 7, 40):
        M = np.full(states.size, float(stroh.legendre_factor(m)))
        for layer, indices, Z0 in (("de", stroh.FULL, stroh.inner_impedance(M, states.P)),
                                   ("elastic", stroh.MECHANICAL, np.zeros((states.size, 2, 2)))):
            sweep = impedance.layer_sweep(states, M, layer, indices)
            assert m < 40 or sweep.n[0] != sweep.n[1]                        # then one member is padded
            pad = np.arange(sweep.propagators.shape[1]) >= sweep.n.min()
            short = int(np.argmin(sweep.n))
            assert np.array_equal(sweep.propagators[short, pad],
                                  np.broadcast_to(np.eye(len(indices)), (pad.sum(), len(indices), len(indices))))
            Z1, s1, l1 = impedance.sweep_impedance(sweep.propagators, Z0)
            Z2, s2, l2 = impedance.layer_impedance(states, M, layer, indices, Z0)
            assert np.array_equal(s1, s2)
            assert np.abs(l1 - l2).max() <= 1e-12 * (1.0 + np.abs(l1).max())
            assert np.abs(Z1 - Z2).max() <= 1e-12 * np.abs(Z1).max()
