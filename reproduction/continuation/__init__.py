"""Numerical continuation of F(x, p) = 0 in one parameter p, independent of any discretisation.

Separate pieces with narrow interfaces (in the spirit of BifurcationKit.jl):

* the problem (`problem.Problem`): residual, factorised Jacobian, dF/dp, inner product; the arclength metric;
* the settings (`settings.Settings`): one class for every step size, tolerance and safeguard;
* the correctors (`corrector`): Newton at fixed p, on the pseudo-arclength hyperplane, and for small dense systems;
* the algorithms: `arclength.pseudo_arclength` (predictor, corrector, step control, stopping rules) and
  `natural_stepping.natural`; `result.replay` reads a saved branch as a run with other stopping rules;
* the detection (`events.Event`): test functions evaluated at every point, whose zeros are located on the path;
* the branch (`branch.Branch`): the points as data, saved as they are found, resumable;
* leaving a branch at a bifurcation (`switching`) and imperfection sensitivity (`imperfection`).
"""

from reproduction.continuation.arclength import pseudo_arclength
from reproduction.continuation.branch import Branch, Point
from reproduction.continuation.corrector import (
                                                 Correction,
                                                 bordered_newton,
                                                 damped_newton,
                                                 difference_jacobian,
                                                 newton,
                                                 tangent_at,
)
from reproduction.continuation.events import JUMP, MINIMUM_TOL, Event, Located, locate_minimum, locate_zero
from reproduction.continuation.natural_stepping import natural
from reproduction.continuation.problem import LinearSolve, Problem, arclength_norm, unit_vector
from reproduction.continuation.result import Result, replay
from reproduction.continuation.settings import PREDICTORS, Settings

__all__ = ["Branch", "Correction", "Event", "JUMP", "LinearSolve", "Located", "MINIMUM_TOL", "PREDICTORS", "Point",
           "Problem", "Result", "Settings", "arclength_norm", "bordered_newton", "damped_newton", "difference_jacobian",
           "locate_minimum", "locate_zero", "natural", "newton", "pseudo_arclength", "replay", "tangent_at",
           "unit_vector"]
