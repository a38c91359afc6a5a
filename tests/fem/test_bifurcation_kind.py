"""The classification of a bifurcation from its normal form (`normal_form.bifurcation_kind`): transcritical only
where the cubic term is resolved, both in amplitude and as more than a cancellation of its cells."""

import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction.fem.axisymmetric.normal_form import AMPLITUDE_RESOLUTION, CANCELLATION, bifurcation_kind  # noqa: E402


def test_a_cancelled_cubic_term_is_a_pitchfork_whatever_its_size_against_b4():
    b4, c2 = -11.26, 0.3
    # the volume-controlled necking of the coarse DE monolayer under two BLAS libraries: a3 = -9.0e-6 is 2.4e-6 of
    # |b4|/3, above the amplitude resolution, but 1.4e-6 of the sum of its cells' magnitudes 6.6
    a3 = -9.033e-6
    assert abs(3 * a3) > AMPLITUDE_RESOLUTION * abs(b4) and abs(a3) < CANCELLATION * 6.615
    assert bifurcation_kind(a3, b4, c2, 1.0, a3_cells=6.615).startswith("pitchfork")
    assert bifurcation_kind(a3, b4, c2, 1.0, a3_cells=abs(a3) / (2 * CANCELLATION)) == "transcritical"


def test_the_side_of_a_pitchfork_follows_the_direction_of_the_path():
    # the branch p - p_c = -b4 a^2 / (6 c2) lies at p > p_c here: beyond the loads of a path with dp > 0
    assert bifurcation_kind(0.0, -11.26, 0.3, 1.0) == "pitchfork-supercritical"
    assert bifurcation_kind(0.0, -11.26, 0.3, -1.0) == "pitchfork-subcritical"
    # the even m = 4 near miss of t^e = 0.9 (coarse mesh): a3 = 37.5, 0.51 of its cells' magnitudes
    assert bifurcation_kind(37.47, -2405.0, 0.3, -1.0, a3_cells=72.92) == "transcritical"
