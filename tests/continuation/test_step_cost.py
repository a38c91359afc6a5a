"""What makes a finite-element continuation step cheaper, on small problems with known answers: the cubic
predictor (fourth order in the step), which passes folds and bifurcations as the others do, and resumes as the
uninterrupted run."""

import dataclasses
import math

import numpy as np
import pytest

from reproduction import continuation
from reproduction.continuation.arclength import _predict
from reproduction.continuation.branch import Branch
from reproduction.errors import InputError
from tests.continuation.test_continuation import Fold, Pitchfork


class Circle:
    """F(x, p) = x^2 + p^2 - 1: the branch is the unit circle, its arclength the angle."""

    def inner(self, a, b):
        return float(np.dot(a, b))


def _on_circle(t: float):
    return np.array([math.cos(t)]), math.sin(t)


def _tangent_on_circle(t: float):
    return np.array([-math.sin(t)]), math.cos(t)


def _prediction_error(predictor: str, h: float) -> float:
    """The distance from the circle's point at arclength h beyond t = 0 of the prediction from t = -h and t = 0."""
    s = continuation.Settings(predictor=predictor)
    branch = Branch()
    for t in (-h, 0.0):
        x, p = _on_circle(t)
        branch.append(p, x, {})
    tangents = (_tangent_on_circle(-h), _tangent_on_circle(0.0))
    x, p, _ = _predict(Circle(), s, branch, branch.state(-1), tangents, h, 0)
    x_true, p_true = _on_circle(h)
    return math.hypot(float(x[0] - x_true[0]), p - p_true)


def test_the_cubic_predictor_is_fourth_order_and_the_quadratic_third():
    for predictor, order in (("quadratic", 3), ("cubic", 4)):
        errors = [_prediction_error(predictor, h) for h in (0.08, 0.04, 0.02)]
        rates = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
        assert all(abs(rate - order) < 0.25 for rate in rates), (predictor, rates)
    assert _prediction_error("cubic", 0.04) < 0.05 * _prediction_error("quadratic", 0.04)


def test_the_cubic_predictor_without_the_earlier_tangent_is_the_quadratic():
    s_cubic, s_quad = continuation.Settings(predictor="cubic"), continuation.Settings(predictor="quadratic")
    branch = Branch()
    for t in (-0.1, 0.0):
        x, p = _on_circle(t)
        branch.append(p, x, {})
    last = (None, _tangent_on_circle(0.0))
    cubic = _predict(Circle(), s_cubic, branch, branch.state(-1), last, 0.1, 0)
    quadratic = _predict(Circle(), s_quad, branch, branch.state(-1), last, 0.1, 0)
    assert np.array_equal(cubic[0], quadratic[0]) and cubic[1] == quadratic[1]


def test_the_cubic_predictor_passes_a_fold_and_resumes_as_the_uninterrupted_run(tmp_path):
    """With reuse_factorisation the tangents are those of the points, so a resumed run, which factorises the
    last point but one again for its tangent, predicts as the uninterrupted one."""
    s = continuation.Settings(ds=0.05, ds_max=0.2, direction=1, p_min=-1.01, predictor="cubic",
                              reuse_factorisation=True)
    whole = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, s, quiet=True)
    x, p = whole.branch.column("a"), whole.branch.column("p")
    assert whole.status == "left parameter range" and x[-1] > 1.0
    assert np.max(np.abs(x**2 + p)) < 1e-9
    (fold,) = whole.branch.events("fold")
    assert abs(fold.p) < 1e-4
    path = tmp_path / "fold"
    first = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0,
                                          dataclasses.replace(s, max_steps=6),
                                          branch=Branch(path), quiet=True)
    assert first.status == "max steps"
    resumed = continuation.pseudo_arclength(Fold(), None, None, s, branch=Branch.open(path), quiet=True)
    for column in ("p", "a", "ds", "angle", "newton"):
        assert np.allclose(resumed.branch.column(column), whole.branch.column(column), rtol=1e-12, atol=1e-14), column


def test_an_unknown_predictor_raises_input_error():
    with pytest.raises(InputError, match="predictor.*cubic"):
        continuation.Settings(predictor="quartic")


@pytest.mark.parametrize("predictor", ["quadratic", "cubic"])
def test_the_cubic_predictor_flags_the_pitchfork_as_the_quadratic_does(predictor):
    """The fundamental branch of the pitchfork from p = 1 down through the bifurcation at p = 0 (J's lowest
    eigenvalue is p there): flagged within a bracket of locate_ds, and the lowest eigenvalue has the sign of p at
    every computed point, so no sign change lies unseen between two of them."""
    s = continuation.Settings(ds=0.05, ds_max=0.1, direction=-1, p_min=-0.5, p_max=2.0, predictor=predictor,
                              reuse_factorisation=True, contraction=0.5)
    result = continuation.pseudo_arclength(Pitchfork(), np.zeros(5), 1.0, s, quiet=True)
    (event,) = result.branch.events("bifurcation")
    assert abs(event.p) < 2e-3
    eig0, p = result.branch.column("eig0"), result.branch.column("p")
    assert np.allclose(eig0, p, atol=1e-9) and np.all(np.sign(eig0) == np.sign(p))
    assert np.max(np.abs(result.branch.column("a"))) < 1e-9  # stayed on a = 0
