"""The march (reproduction.continuation.march) on a family with a known answer: the roots of

    f(x; p) = (x - 2)(x^2 - p),    roots 2 and ±sqrt(p),

continued as one batch of three members from p = 1 down to p = -0.5 through given stops.  The pair ±sqrt(p)
meets at the turn p = 0 (f = f_x = 0) and cannot be continued beyond it; the root 2 goes on to the end."""

import math

import numpy as np
import pytest

from reproduction.continuation import MarchSettings, Trial, bend_step, march
from reproduction.errors import ConvergenceError, InputError

STOPS = (0.64, 0.25, 0.01, -0.3)


def f(x, p):
    return (x - 2.0) * (x * x - p)


def f_x(x, p):
    return (x * x - p) + 2.0 * x * (x - 2.0)


def f_p(x, p):
    return -(x - 2.0)


class Roots:
    """The caller's side: the implicit predictor dx/dp = -f_p/f_x and Newton's method, every member at once."""

    def __init__(self, x0, p0):
        self.x = np.array(x0, float)
        self.slope = -f_p(self.x, p0) / f_x(self.x, p0)
        self.points = [(p0, self.x.copy())]
        self.tried = []

    def trial(self, p, p_new, members, expected):
        pred = self.x[members] + (p_new - p) * self.slope[members]
        x = pred.copy()
        for _ in range(30):
            x = x - f(x, p_new) / f_x(x, p_new)
        ok = np.abs(f(x, p_new)) < 1e-13
        self.tried.append((p, p_new, expected))

        def adopt():
            self.x[members] = x
            self.slope[members] = -f_p(x, p_new) / f_x(x, p_new)
            self.points.append((p_new, self.x.copy()))
            return ()
        return Trial(ok, np.abs(x - pred), adopt)


@pytest.fixture(scope="module")
def marched():
    roots = Roots([2.0, 1.0, -1.0], 1.0)
    lost = []
    settings = MarchSettings(bend=1e-3)
    done = march(roots.trial, 1.0, -0.5, [True, True, True], STOPS, settings,
                 lambda k, p: lost.append((k, p, roots.x[k])))
    return roots, done, lost, settings


def test_stops_are_visited_exactly_and_every_point_is_a_root(marched):
    """Each stop (and the end) is a point of the march, to the last bit; every point holds the three exact roots
    (2, ±sqrt(p)) to 1e-12 while the pair lives, and 2 alone after the turn."""
    roots, done, _, _ = marched
    ps = [p for p, _ in roots.points]
    assert ps == done.p and ps[0] == 1.0 and ps[-1] == -0.5
    for stop in STOPS:
        assert stop in ps
    assert np.all(np.diff(ps) < 0)
    for p, x in roots.points:
        assert x[0] == pytest.approx(2.0, abs=1e-12)
        if p >= done.lost[0][1]:
            assert x[1] == pytest.approx(math.sqrt(p), abs=1e-12) and x[2] == pytest.approx(-math.sqrt(p), abs=1e-12)


def test_the_pair_is_lost_at_the_turn_and_the_third_root_goes_on(marched):
    """The two roots ±sqrt(p) cannot be continued past p = 0: both are handed to `lost` at the same p, within a
    few minimum steps (ds_min of the range 1.5) of the turn, at their last points ±sqrt(p); the root 2 reaches
    the end, from a restarted step (shrink * ds of the range), and the march refused the steps that crossed the
    turn."""
    roots, done, lost, settings = marched
    assert [k for k, _, _ in lost] == [1, 2] and [(k, p) for k, p, _ in lost] == done.lost
    p_lost = lost[0][1]
    assert lost[1][1] == p_lost
    assert 0.0 < p_lost < 20 * settings.ds_min * 1.5
    assert [x for _, _, x in lost] == pytest.approx([math.sqrt(p_lost), -math.sqrt(p_lost)], abs=1e-12)
    assert done.refused > 0
    after = [(p, x) for p, x in roots.points if p < p_lost]
    assert after[0][0] == pytest.approx(p_lost - settings.shrink * settings.ds * 1.5, abs=1e-15)
    assert all(x[0] == pytest.approx(2.0, abs=1e-12) for _, x in after)


def test_steps_keep_the_predictor_miss_below_the_accepted_one(marched):
    """Every accepted step's linear predictor (from the exact slope at its start) misses the exact root by at most
    accept * bend, and the steps shrink towards the turn, where the curve bends."""
    roots, done, _, s = marched
    for (pa, xa), (pb, _) in zip(roots.points[:-1], roots.points[1:]):
        if pb > done.lost[0][1]:
            for k in (1, 2):
                exact = math.copysign(math.sqrt(pb), xa[k])
                pred = xa[k] + (pb - pa) / (2.0 * xa[k])
                assert abs(exact - pred) <= s.accept * s.bend
    steps = -np.diff([p for p, _ in roots.points if p > 0.02])
    assert steps[-1] < 0.1 * steps.max()


def test_the_expected_miss_is_the_step_rule_s_forecast(marched):
    """`expected` handed to the trial is the last accepted miss scaled by the squared step ratio (the miss of a
    linear predictor grows like the step squared): at the first trial, bend itself."""
    roots, _, _, s = marched
    p, p_new, expected = roots.tried[0]
    assert expected == pytest.approx(s.bend * ((p_new - p) / (s.ds * 1.5)) ** 2, rel=1e-12)


def test_bend_step():
    """The step that would miss by bend (margin 0.9), at most twice the last; an exact predictor doubles."""
    assert bend_step(0.1, 1e-3 / 4, 1e-3) == pytest.approx(0.1 * 0.9 * 2.0, rel=1e-14)
    assert bend_step(0.1, 4e-3, 1e-3) == pytest.approx(0.1 * 0.9 * 0.5, rel=1e-14)
    assert bend_step(0.1, 0.0, 1e-3) == pytest.approx(0.2, rel=1e-14)


def test_a_member_that_cannot_be_continued_is_an_error_without_a_handler():
    roots = Roots([1.0], 1.0)
    with pytest.raises(ConvergenceError, match="cannot be continued"):
        march(roots.trial, 1.0, -0.5, [True])


def test_settings_are_checked():
    for bad in ({"bend": 0.0}, {"accept": 0.5}, {"ds": 2.0}, {"ds_min": 0.1, "ds": 0.05}, {"shrink": 1.0}):
        with pytest.raises(InputError, match="march"):
            MarchSettings(**bad)
