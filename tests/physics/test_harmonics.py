"""Spherical harmonics, the O(3) action and its isotropy types (reproduction.physics.harmonics): pure numpy checks."""

import math

import numpy as np
import pytest

from reproduction.errors import InputError
from reproduction.physics import harmonics


def test_real_harmonics_are_orthonormal():
    points, weights = harmonics.sphere_rule(16)
    assert weights.sum() == pytest.approx(4 * math.pi)
    Y = harmonics.real_harmonics(points, 8)
    gram = Y.T @ (weights[:, None] * Y)
    assert np.abs(gram - np.eye(harmonics.n_harmonics(8))).max() < 1e-12


def test_fit_recovers_a_field_and_refuses_too_few_points():
    rng = np.random.default_rng(3)
    points = rng.normal(size=(400, 3))
    points /= np.linalg.norm(points, axis=1)[:, None]
    c = rng.normal(size=harmonics.n_harmonics(6))
    values = harmonics.real_harmonics(points, 6) @ c
    assert np.allclose(harmonics.fit(*harmonics.normal_equations(points, values, 6)), c, atol=1e-10)
    e = harmonics.degree_energies(c)
    assert harmonics.dominant_degree(c) == (int(np.argmax(e)), pytest.approx(e.max() / e.sum()))
    with pytest.raises(InputError, match="do not resolve"):
        harmonics.fit(*harmonics.normal_equations(points[:20], values[:20], 6))


def test_rotation_matrices_represent_O3():
    rng = np.random.default_rng(0)
    g1 = harmonics.rotation(rng.normal(size=3), 0.7)
    g2 = harmonics.rotation(rng.normal(size=3), 2.1)
    for l in (3, 4, 5):
        D1, D2, D12 = (harmonics.rotation_matrix(l, g) for g in (g1, g2, g1 @ g2))
        assert np.allclose(D12, D1 @ D2, atol=1e-10)
        assert np.allclose(D1.T @ D1, np.eye(2 * l + 1), atol=1e-10)
        assert np.allclose(harmonics.rotation_matrix(l, -np.eye(3)), (-1) ** l * np.eye(2 * l + 1), atol=1e-10)


def character(l: int, angle: float) -> float:
    """The character of a rotation by `angle` on V_l: sin((l + 1/2) angle) / sin(angle/2)."""
    return 2 * l + 1 if angle == 0 else math.sin((l + 0.5) * angle) / math.sin(angle / 2)


@pytest.mark.parametrize("l", [2, 3, 4, 5, 6])
def test_fixed_spaces_match_the_character_formula(l):
    """dim Fix(H) = (1/|H|) sum_h chi_l(h) for the octahedral group (classes: 1 e, 8 C3, 3 C2, 6 C4, 6 C2') and
    the dihedral groups D_n (e, C_n^k, n flips): an independent check of the numerical fixed spaces."""
    classes = [(1, 0.0), (8, 2 * math.pi / 3), (3, math.pi), (6, math.pi / 2), (6, math.pi)]
    dim_O = sum(k * character(l, a) for k, a in classes) / 24
    _, generators = harmonics._candidates(l)["O"]
    assert harmonics.fixed_space(l, generators).shape[1] == round(dim_O)
    for n in range(2, l + 2):
        dim_D = (sum(character(l, 2 * math.pi * k / n) for k in range(n)) + n * character(l, math.pi)) / (2 * n)
        _, generators = harmonics._candidates(l)[f"D{n}"]
        assert harmonics.fixed_space(l, generators).shape[1] == round(dim_D)


def test_axial_types_of_the_paper_modes():
    """m = 4 (t^e = 0.9): the axisymmetric and the octahedral (cubic) directions; m = 5 (t^e = 0.95, 1): the
    axisymmetric twisted O(2)^- and four twisted dihedral directions."""
    assert [t.name for t in harmonics.axial_types(4)] == ["O(2)", "O"]
    assert sorted(t.name for t in harmonics.axial_types(5)) == ["D2^d", "D3^d", "D4^d", "D5^d", "O(2)^-"]
    assert [t.name for t in harmonics.axial_types(2)] == ["O(2)"]
    axisymmetric = harmonics.axial_types(4)[0].vector
    assert abs(axisymmetric[4]) == pytest.approx(1.0)  # Y_40
    for t in harmonics.axial_types(5):
        for g in t.generators:
            assert np.allclose(harmonics.rotation_matrix(5, g) @ t.vector, t.vector, atol=1e-8)


def test_shape_invariants_tell_the_types_apart_in_any_orientation():
    g = harmonics.rotation([0.3, -1.0, 0.5], 1.3)
    for l in (4, 5):
        D = harmonics.rotation_matrix(l, g)
        types = harmonics.axial_types(l)
        found = {t.name: harmonics.shape_invariants(t.vector) for t in types}
        for t in types:
            assert harmonics.shape_invariants(D @ t.vector) == pytest.approx(found[t.name], abs=1e-10)
        for name in harmonics.type_invariants(l):  # for l = 4 both signs of each type: O(2)+-, O+-
            v = harmonics.signed_vector(l, name)
            assert harmonics.nearest_type(D @ v) == (name, pytest.approx(0.0, abs=1e-9))
        pairs = np.array(list(found.values()))
        gaps = [np.linalg.norm(a - b) for i, a in enumerate(pairs) for b in pairs[i + 1:]]
        assert min(gaps) > 0.05  # distinct types, distinct shapes
    with pytest.raises(InputError):
        harmonics.shape_invariants(np.zeros(9))


def test_even_degrees_tell_the_two_signs_of_a_type_apart():
    """Y_40 (poles out, third moment > 0) and -Y_40 are both of type O(2) but not the same shape; for odd l,
    -I maps v to -v and one name serves."""
    assert sorted(harmonics.type_invariants(4)) == ["O(2)+", "O(2)-", "O+", "O-"]
    y40 = np.zeros(9)
    y40[4] = 1.0
    assert harmonics.nearest_type(y40)[0] == "O(2)+"
    assert harmonics.nearest_type(-y40)[0] == "O(2)-"
    assert harmonics.signed_vector(4, "O(2)-") == pytest.approx(-y40, abs=1e-9)
    assert sorted(harmonics.type_invariants(5)) == ["D2^d", "D3^d", "D4^d", "D5^d", "O(2)^-"]
    v = harmonics.signed_vector(5, "D3^d")
    assert harmonics.nearest_type(-v) == ("D3^d", pytest.approx(0.0, abs=1e-9))
