"""The settings of a continuation run of a problem (`problem.Problem`), in one class: step sizes, the stopping
rules, the Newton corrector's tolerances and the step control's safeguards (each used where its rule is
implemented: `corrector`, `arclength`, `natural`, `events`).  A march of a batch of members, whose steps are
fractions of its range, has its own (`march.MarchSettings`)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from reproduction.errors import InputError

PREDICTORS = ("secant", "tangent", "quadratic", "cubic")


@dataclass(frozen=True)
class Settings:
    """Step sizes are arclengths in the metric w <dx, dx> + dp^2 (for `natural`: steps in p)."""

    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.1
    direction: int = -1  # initial sign of dp
    p_min: float = -math.inf
    p_max: float = math.inf
    max_steps: int = 200
    predictor: str = "secant"  # "secant", "tangent", "quadratic" or "cubic" (`arclength._predict`)
    state_weight: float = 1.0  # w of the arclength metric
    # Newton corrector (`corrector`)
    atol: float = 1e-9
    rtol: float = 1e-12  # relative to the residual at the prediction
    stol: float = 1e-11  # or: a Newton step this small (arclength metric) with a residual below 1e3 atol
    max_iterations: int = 12  # Newton iterations (factorisations) of one corrector; with reuse, 3x as many in all
    # None, or: a corrector gives up after this many Newton steps in a row (each from a fresh factorisation) that
    # lowered the residual by less than `contraction` (worth it where a factorisation is dear, as on the 3D shell)
    stall_factorisations: int | None = None
    divergence: float = 1e3  # a residual this many times the prediction's is a failure
    reuse_factorisation: bool = False  # chord steps with the last point's factors (`corrector.bordered_newton`)
    contraction: float = 0.25
    # step control (`arclength`: the refusals and `_next_step`, the growth)
    easy_iterations: int = 3
    growth: float = 2.0
    calm_points: int = 0
    target_angle: float = 0.15
    max_angle: float = 0.3  # radians between successive directions
    max_corrector_ratio: float = 0.5
    max_eigen_change: float = 1.0
    eigen_floor: float = 1e-3
    locate_ds: float = 1e-3
    unchecked_ds: float = 1e-4
    safeguards: bool = True  # False: the bare algorithm (Newton failure alone halves), for comparison

    def __post_init__(self):
        if self.predictor not in PREDICTORS:
            raise InputError(f"predictor {self.predictor!r}: expected one of {', '.join(PREDICTORS)}")
        if self.direction not in (-1, 1):
            raise InputError(f"direction = {self.direction}: expected +1 or -1 (the initial sign of dp)")
        if not 0 < self.ds_min <= self.ds <= self.ds_max:
            raise InputError(f"step sizes must satisfy 0 < ds_min <= ds <= ds_max, got {self.ds_min}, {self.ds}, "
                             f"{self.ds_max}")
        if not self.p_min < self.p_max:
            raise InputError(f"parameter range [{self.p_min}, {self.p_max}] is empty")
        if min(self.max_steps, self.max_iterations, self.stall_factorisations or 1) < 1 or self.calm_points < 0:
            raise InputError(f"max_steps = {self.max_steps}, max_iterations = {self.max_iterations} and "
                             f"stall_factorisations = {self.stall_factorisations} must be >= 1, calm_points = "
                             f"{self.calm_points} >= 0")
        if not 0 < self.contraction < 1 or not self.target_angle > 0:
            raise InputError(f"contraction = {self.contraction} must lie in (0, 1) and target_angle = "
                             f"{self.target_angle} be positive")

    def to_dict(self) -> dict:
        return {k: (str(v) if isinstance(v, float) and math.isinf(v) else v) for k, v in asdict(self).items()}
