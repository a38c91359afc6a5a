"""Koiter's limit-point law (reproduction.continuation.imperfection) on synthetic limit points with known parameters."""

import numpy as np
import pytest

from reproduction.continuation.imperfection import fit_limit_points
from reproduction.errors import InputError

DELTAS = np.array([3e-6, 5e-6, 1e-5, 2e-5, 4e-5, 8e-5])


def law(delta, P_c, C, eps, D, q):
    s = np.abs(delta) - eps
    return P_c + C * s**q + D * s


@pytest.mark.parametrize("kind,q", [("transcritical", 0.5), ("pitchfork", 2 / 3)])
@pytest.mark.parametrize("eps", [1.9e-6, 0.0, -4e-6])
def test_recovers_threshold_and_intrinsic_imperfection(kind, q, eps):
    # the size of the coarse-mesh fit of docs/postbuckling.md: P_c = -0.7937, C = 2.74, D = 11
    P = law(DELTAS, -0.7937, 2.74, eps, 11.0, q)
    fit = fit_limit_points(-DELTAS, P, kind)  # the sign of delta does not matter
    assert fit.exponent == pytest.approx(q)
    assert fit.P_c == pytest.approx(-0.7937, abs=1e-10)
    assert fit.C == pytest.approx(2.74, rel=1e-6)
    assert fit.eps == pytest.approx(eps, abs=1e-11)
    assert fit.residual < 1e-10
    assert fit.limit_point(1e-5) == pytest.approx(law(1e-5, -0.7937, 2.74, eps, 11.0, q), abs=1e-10)


def test_noisy_limit_points_give_the_threshold_to_the_noise_level():
    rng = np.random.default_rng(1)
    P = law(DELTAS, -0.79, 2.7, 2e-6, 10.0, 0.5) + 1e-7 * rng.standard_normal(len(DELTAS))
    fit = fit_limit_points(DELTAS, P)
    assert fit.P_c == pytest.approx(-0.79, abs=2e-5)
    assert fit.residual < 1e-6


def test_the_threshold_barely_depends_on_the_exponent():
    """Four parameters on six runs also fit the wrong exponent closely (the residual does not decide q: the
    kind of bifurcation does, from the branches); the threshold moves by less than 0.2% with it."""
    P = law(DELTAS, -0.05, 0.4, 0.0, 0.0, 2 / 3)
    assert fit_limit_points(DELTAS, P, "transcritical").P_c == pytest.approx(-0.05, rel=2e-3)


def test_without_intrinsic_imperfection():
    P = law(DELTAS[:4], -0.3, 1.0, 0.0, 2.0, 0.5)
    fit = fit_limit_points(DELTAS[:4], P, intrinsic=False)
    assert fit.eps == 0.0 and fit.P_c == pytest.approx(-0.3, abs=1e-12)


@pytest.mark.parametrize("delta,P,kind,message", [
    (DELTAS[:4], np.ones(4), "transcritical", "at least 5"),
    (DELTAS, np.ones(5), "transcritical", "same length"),
    (np.r_[0.0, DELTAS[1:]], np.ones(6), "transcritical", "non-zero"),
    (np.r_[DELTAS[:5], DELTAS[0]], np.ones(6), "transcritical", "distinct"),
    (DELTAS, np.r_[np.ones(5), np.nan], "transcritical", "finite"),
    (DELTAS, np.ones(6), "saddle-node", "kind"),
])
def test_bad_input_is_refused(delta, P, kind, message):
    with pytest.raises(InputError, match=message):
        fit_limit_points(delta, P, kind)
