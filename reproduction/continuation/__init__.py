"""Numerical continuation of F(x, p) = 0 in one parameter p, independent of any discretisation.

Separate pieces with narrow interfaces (in the spirit of BifurcationKit.jl):

* the problem (`problem.Problem`): residual, factorised Jacobian, dF/dp, inner product; the arclength metric;
* the settings (`settings.Settings`): one class for every step size, tolerance and safeguard;
* the correctors (`corrector`): Newton at fixed p, on the pseudo-arclength hyperplane, and for small dense systems;
* the algorithms: `arclength.pseudo_arclength` (predictor, corrector, step control, stopping rules) and
  `natural_stepping.natural`; `result.replay` reads a saved branch as a run with other stopping rules;
* the march (`march.march`, `march.MarchSettings`): natural continuation of a batch of members from p0 to p1
  through given stops, steps by the predictor's miss (`bend_step`), the caller supplying one predictor-corrector
  step (the traced phase boundaries and codimension-two curves of `reproduction.boundaries`);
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
from reproduction.continuation.march import Marched, MarchSettings, Trial, bend_step, march
from reproduction.continuation.natural_stepping import natural
from reproduction.continuation.problem import LinearSolve, Problem, arclength_norm, unit_vector
from reproduction.continuation.result import Result, replay
from reproduction.continuation.settings import PREDICTORS, Settings

__all__ = ["Branch", "Correction", "Event", "JUMP", "LinearSolve", "Located", "MINIMUM_TOL", "MarchSettings", "Marched",
           "PREDICTORS", "Point", "Problem", "Result", "Settings", "Trial", "arclength_norm", "bend_step",
           "bordered_newton", "damped_newton", "difference_jacobian", "locate_minimum", "locate_zero", "march",
           "natural", "newton", "pseudo_arclength", "replay", "tangent_at", "unit_vector"]
