"""Electric breakdown along a loading path and the failure types of the paper's Fig. 1.

The breakdown field is Ē_B(λ_i) = Ē_B0 λ_i^k (Ē = E √(ε/μ^d); k = 0: a constant field), with λ_i the hoop
stretch of the DE layer at the inner electrode, where the true field is largest (E_r = Q̄/r^2 falls through
the layer, eqs. max1sphere, connection).  A state breaks down where Ē = Q̄/r_i^2 >= Ē_B, i.e. where the
breakdown margin m(λ_i) = Ē(λ_i)/λ_i^k reaches Ē_B0.

Along a path from its start (Fig. 1; the snap-through is the first limit point of the stepped load, from which
the balloon jumps at the held loads to the target, the equilibrium at the same loads on the stiffened branch):

* "I": breakdown on the stable loading branch, before the snap-through (or on a path that has none);
* "II": the snap-through carries the balloon past breakdown: a state of the jump (at the loads of the limit
  point, from it to the target) reaches Ē_B;
* "III": the balloon survives the snap-through (it may break down later on the stiffened branch);
* "locking": the snap-through has no target within the material's window (the stepped load does not regain its
  value before the Gent locking stretch, or `lambda_range`) and the jump does not reach Ē_B: the balloon is carried
  to the locking stretch, where the model ends (a mechanical failure, not a survival);
* "none": a path without a snap-through that never breaks down;
* when the first bifurcation (m >= 1, the stability ask) comes before the snap-through, the spherical path ends
  there: "breakdown before bifurcation" if breakdown comes first, else "bifurcation".

Each type is an interval of Ē_B0 bounded by the largest margin over a part of the path: `breakdown_limits` finds
those once per path and `failure_type` compares Ē_B0 with them, so a phase diagram over Ē_B0 costs one path.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from reproduction.errors import InputError
from reproduction.physics import controls, radial
from reproduction.scene import Geometry, Loading, Material

TYPES = ("I", "II", "III", "locking", "none", "breakdown before bifurcation", "bifurcation")
#: Grid points on each part of a path where the margin is maximised or crossed (then refined).
SAMPLES = 401


def breakdown_field(lambda_i, E_B0: float, exponent: float = 0.0):
    """Ē_B(λ_i) = Ē_B0 λ_i^k."""
    return E_B0 * np.asarray(lambda_i, float) ** exponent


def margin(lambda_i, loading: Loading, geometry: Geometry, material: Material, n: int = radial.DEFAULT_QUADRATURE):
    """Ē/λ_i^k at the inner electrode along the loading's path: breakdown where it reaches Ē_B0."""
    lam = np.asarray(lambda_i, float)
    return controls.states(lam, loading, geometry, material, n)["E"] / lam**loading.breakdown_exponent


def jump_field(lambda_i, snap: dict, loading: Loading, geometry: Geometry):
    """Ē at the inner electrode of the spherical states a snap-through passes at the loads of the limit point
    `snap`: the voltage V̄_s held gives Q̄ = V̄_s q(λ_i), the charge Q̄_s held gives Q̄ = Q̄_s."""
    lam = np.asarray(lambda_i, float)
    Q = snap["V"] * radial.charge_per_voltage(lam, geometry) if loading.electrical == "V" else snap["Q"]
    return Q / (lam * geometry.R_i) ** 2


def _largest(f, a: float, b: float) -> tuple[float, float]:
    """(max f, argmax) on [a, b] (either order): a grid, then a bounded search around an interior maximum."""
    grid = np.linspace(a, b, SAMPLES)
    values = f(grid)
    k = int(np.nanargmax(values))
    if 0 < k < SAMPLES - 1:
        lo, hi = sorted((grid[k - 1], grid[k + 1]))
        best = minimize_scalar(lambda x: -f(np.array([x]))[0], bounds=(lo, hi), method="bounded",
                               options={"xatol": 1e-12})
        if -best.fun > values[k]:
            return float(-best.fun), float(best.x)
    return float(values[k]), float(grid[k])


def _first_crossing(f, a: float, b: float, level: float) -> float | None:
    """The first λ from a towards b where f reaches `level` (None if it does not)."""
    top, where = _largest(f, a, b)
    if top < level:
        return None
    grid = np.linspace(a, b, SAMPLES)
    # the refined maximum closes the grid where the crossing is narrower than its spacing
    grid = np.sort(np.append(grid, where))
    grid = grid if b > a else grid[::-1]
    values = f(grid) - level
    k = int(np.argmax(values >= 0.0))
    if k == 0:
        return float(a)
    return float(brentq(lambda x: f(np.array([x]))[0] - level, grid[k - 1], grid[k], xtol=1e-14, rtol=1e-15))


@dataclass(frozen=True)
class BreakdownLimits:
    """The critical Ē_B0 of a path: `before_snap`, the largest margin between the start and the snap-through (the
    whole path without one); `over_jump`, the largest margin of the states of the jump (NaN without a snap);
    `before_bifurcation`, the largest margin up to the first bifurcation when it precedes the snap (else NaN).
    `snap`, `target`: the limit point (a state) and the λ_i of the target (None: no snap, or no target in the
    material's window); `bifurcation`: {m, lambda_i, ...} or None."""

    before_snap: float
    over_jump: float
    before_bifurcation: float
    snap: dict | None
    target: float | None
    bifurcation: dict | None

    def to_dict(self) -> dict:
        nan = lambda x: None if math.isnan(x) else x
        return {"before_snap": self.before_snap, "over_jump": nan(self.over_jump),
                "before_bifurcation": nan(self.before_bifurcation)}


def path_snap_through(path, loading: Loading, geometry: Geometry, material: Material,
                 n: int = radial.DEFAULT_QUADRATURE) -> tuple[dict | None, float | None]:
    """The snap-through of a path: its first limit point after the start (a state dict) and the λ_i of the
    target (`controls.snap_target`); (None, None) without one."""
    direction = np.sign(path.end - path.start)
    points = [p for p in controls.limit_points(loading, geometry, material, loading.lambda_range, n)
              if 0.0 < (p["lambda_i"] - path.start) * direction <= (path.end - path.start) * direction]
    if not points:
        return None, None
    snap = min(points, key=lambda p: abs(p["lambda_i"] - path.start))
    return snap, controls.snap_target(snap["lambda_i"], loading, geometry, material, direction, n)


def breakdown_limits(path, loading: Loading, geometry: Geometry, material: Material, bifurcation: dict | None = None,
                     n: int = radial.DEFAULT_QUADRATURE) -> BreakdownLimits:
    """The critical breakdown fields of a path (`BreakdownLimits`); `bifurcation`: the path's first bifurcation
    ({m, lambda_i, ...} from the stability ask) or None."""
    f = lambda lam: margin(lam, loading, geometry, material, n)
    snap, target = path_snap_through(path, loading, geometry, material, n)
    end = path.end if snap is None else snap["lambda_i"]
    before_snap = _largest(f, path.start, end)[0]
    over_jump = math.nan
    if snap is not None:
        stop = target if target is not None else radial.lambda_window(geometry, material, loading.lambda_range)[1]
        jump = lambda lam: jump_field(lam, snap, loading, geometry) / lam**loading.breakdown_exponent
        over_jump = _largest(jump, snap["lambda_i"], stop)[0]
    before_bifurcation = math.nan
    if bifurcation is not None and abs(bifurcation["lambda_i"] - path.start) < abs(end - path.start):
        before_bifurcation = _largest(f, path.start, bifurcation["lambda_i"])[0]
    return BreakdownLimits(before_snap, over_jump, before_bifurcation, snap, target, bifurcation)


def failure_type(found: BreakdownLimits, E_B0: float) -> str:
    """The failure type (`TYPES`) of a path with these thresholds at the breakdown field Ē_B0."""
    if not math.isnan(found.before_bifurcation):
        return "breakdown before bifurcation" if E_B0 <= found.before_bifurcation else "bifurcation"
    if E_B0 <= found.before_snap:
        return "I"
    if found.snap is None:
        return "none"
    if E_B0 <= found.over_jump:
        return "II"
    return "III" if found.target is not None else "locking"


def ended(path, loading: Loading, n: int = radial.DEFAULT_QUADRATURE):
    """The path up to the first state whose field reaches Ē_B (the path itself without a breakdown field or when
    it never breaks down; no longer than its start when the start already breaks down)."""
    if loading.breakdown is None:
        return path
    f = lambda lam: margin(lam, loading, path.geometry, path.material, n)
    stop = _first_crossing(f, path.start, path.end, loading.breakdown)
    return path if stop is None else dataclasses.replace(path, end=stop)


def failure(path, loading: Loading, geometry: Geometry, material: Material, bifurcation: dict | None = None,
            n: int = radial.DEFAULT_QUADRATURE) -> dict:
    """How the path fails at the scene's breakdown field: {type, lambda_i, P, V, Q, E} of the state where the
    spherical path ends (the breakdown, or for "II" the snap-through whose jump breaks down, for "bifurcation"
    the bifurcation; None where it does not end), with Ē_B there, the snap-through, the bifurcation and the
    critical fields (`BreakdownLimits.to_dict`)."""
    if loading.breakdown is None:
        raise InputError("a failure type needs a breakdown field (loading.breakdown)")
    E_B0, k = loading.breakdown, loading.breakdown_exponent
    found = breakdown_limits(path, loading, geometry, material, bifurcation, n)
    kind = failure_type(found, E_B0)
    f = lambda lam: margin(lam, loading, geometry, material, n)
    where, reason = None, None
    if kind in ("I", "breakdown before bifurcation"):
        where = _first_crossing(f, path.start, path.end, E_B0)
    elif kind == "II":
        where = found.snap["lambda_i"]
    elif kind == "bifurcation":
        where = bifurcation["lambda_i"]
    elif kind == "III":
        if (path.end - found.target) * (path.end - path.start) > 0:
            where = _first_crossing(f, found.target, path.end, E_B0)
        if where is None:
            reason = f"the stiffened branch does not break down before the path ends (λ_i = {path.end:.6g})"
    elif kind == "locking":
        reason = "the snap-through carries the balloon to the locking stretch without reaching the breakdown field"
    else:
        reason = "no snap-through and no breakdown on the path"
    state = ({key: None for key in ("lambda_i", "P", "V", "Q", "E")} if where is None
             else controls.state_at(where, loading, geometry, material, n))
    out = {"type": kind, **{key: state[key] for key in ("lambda_i", "P", "V", "Q", "E")},
           "E_B": None if where is None else float(breakdown_field(where, E_B0, k)),
           "snap": (None if found.snap is None
                    else {"lambda_i": found.snap["lambda_i"], "target_lambda_i": found.target}),
           "bifurcation": bifurcation, "critical_breakdown": found.to_dict()}
    if reason is not None:
        out["reason"] = reason
    return out
