"""Codimension-one events of the first bifurcation as augmented systems in (u, λ_i), and codimension-two points
traced in a second parameter (Section 4.2, Figs. 4, 6, 7).

Each system is two scaled functions of (u, λ_i) (u the coordinate of the traced parameter p), solved by the
continuation's damped Newton corrector (`continuation.damped_newton`, finite-difference Jacobian):

* "common": g_a = g_b = 0, two modes bifurcating at the same stretch (the first-bifurcation envelope changes mode
  there; Fig. 4), or a mode and LOAD_KEY (a root at the limit point);
* "turn": g = ∂g/∂λ_i = 0, where two roots of one mode meet and vanish (Fig. 7: the critical coating t^e_c, where
  the necking interval of m = 1 closes);
* "load": g = 0 with the control load at a given value (a design boundary at an operating load).

A codimension-two point is one of these systems solved at the other parameters given, and traced as a curve in a
second parameter q (`codim2_curve`) by the continuation's march (`continuation.march`): predictor from the
implicit function theorem, dx/dq = -F_x⁻¹ F_q (`implicit_derivatives`), corrector the damped Newton; Fig. 7's
t^e_c(μ^e/μ^d) and t^e_c(P̄) (`turn_curve`).
"""

from __future__ import annotations

import math

import numpy as np

from reproduction.boundaries.family import Family
from reproduction.boundaries.parameters import parameter
from reproduction.continuation import MarchSettings, Trial, damped_newton, difference_jacobian, march
from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import stability
from reproduction.scene import PAPER_GENT, Geometry, Loading, Material, Scene, StabilitySettings

#: Step of the finite differences of the systems' Jacobians (in u and λ_i).
DIFF_SYSTEM = 1e-5


# --- augmented systems -------------------------------------------------------------------------------------------
#: An augmented system is solved when its residual is below this (its functions are scaled to about 1 at
#: SCALE_OFFSET from a root, so the error in λ_i is then about 1e-15): the step count of the impedance
#: integration, an integer, makes g piecewise smooth at the 1e-12 level, where Newton's steps stall.
RESIDUAL = 1e-12
#: The augmented systems in (u, λ_i): "common" (every key's function vanishes: two modes for a switch, a mode and
#: LOAD_KEY for a root at the limit point), "turn" (a mode's function and its λ_i-derivative), "load" (a mode's
#: function and the control load minus a given value).
SYSTEMS = ("common", "turn", "load")
#: Half-width in λ_i of the central difference of ∂g/∂λ_i in the turn system.
TURN_DIFF = 1e-4
#: The scale of an augmented system's functions is their size this far (in λ_i) from the guess: at a guess on a
#: root (g = 0 there) it is then |g_λ| times this.
SCALE_OFFSET = 1e-3


def scales(family: Family, keys, u0: float, lam0: float) -> np.ndarray:
    """log of the larger |.| of each key's function at (u0, lam0 ± SCALE_OFFSET): the scaling of an augmented
    system's residual (finite at any mode, and not zero for a guess on a root)."""
    keys = np.atleast_1d(np.asarray(keys))
    lam = np.concatenate([np.full(keys.size, lam0 + SCALE_OFFSET), np.full(keys.size, lam0 - SCALE_OFFSET)])
    log_abs = family.terms(np.full(2 * keys.size, u0), lam, np.tile(keys, 2))[1].reshape(2, -1).max(axis=0)
    return np.where(np.isfinite(log_abs), log_abs, 0.0)


def augmented(family: Family, kind: str, keys, u0: float, lam0: float, load: float | None = None, ref=None):
    """The residual F(X) of an augmented system (SYSTEMS) for a batch of points X (k, 2) of (u, λ_i) -> (k, 2),
    every point's functions in one evaluation; each function is divided by exp(ref) (`scales`, by default its
    size at the guess (u0, lam0)), so that F stays finite at any mode; residuals of neighbouring families compare
    when they share `ref`."""
    keys = np.atleast_1d(np.asarray(keys))
    if kind not in SYSTEMS:
        raise InputError(f"unknown augmented system {kind!r}: expected one of {', '.join(SYSTEMS)}")
    if kind == "common" and keys.size != 2 or kind != "common" and keys.size != 1:
        raise InputError(f"system {kind}: {'two keys' if kind == 'common' else 'one mode'} needed, got {keys}")
    if kind == "load" and load is None:
        raise InputError("system load: the value of the control load is needed")
    ref = scales(family, keys, u0, lam0) if ref is None else np.asarray(ref, float)
    shifts = np.array([0.0, TURN_DIFF, -TURN_DIFF]) if kind == "turn" else np.zeros(1)

    def residual(X):
        X = np.asarray(X, float)
        u = np.repeat(X[:, 0], keys.size * shifts.size)
        lam = np.repeat((X[:, 1][:, None] + shifts).ravel(), keys.size)
        sign, log_abs = family.terms(u, lam, np.tile(keys, X.shape[0] * shifts.size))
        f = (sign * np.exp(log_abs - np.tile(ref, X.shape[0] * shifts.size))).reshape(X.shape[0], -1)
        if kind == "common":
            return f
        if kind == "turn":
            return np.stack([f[:, 0], (f[:, 1] - f[:, 2]) / (2.0 * TURN_DIFF)], axis=1)
        P, V = family.loads(X[:, 0], X[:, 1])
        return np.stack([f[:, 0], (P if family.scene.loading.control == "P" else V) - load], axis=1)
    return residual


def solve(family: Family, kind: str, keys, u0: float, lam0: float, load: float | None = None,
          xtol: float = 1e-12) -> tuple[float, float]:
    """(u, λ_i) solving the augmented system `kind` (`augmented`) by the damped Newton corrector from (u0, lam0)."""
    u, lam = damped_newton(augmented(family, kind, keys, u0, lam0, load), (u0, lam0), (1.0, 1.0), xtol, RESIDUAL)
    return float(u), float(lam)


def switch_point(family: Family, ma: int, mb: int, u0: float, lam0: float) -> tuple[float, float]:
    """(u, λ_i) where modes ma and mb bifurcate at the same stretch (g_ma = g_mb = 0), from (u0, lam0)."""
    return solve(family, "common", (ma, mb), u0, lam0)


# --- codimension-two points ---------------------------------------------------------------------------------------
def presence(family: Family, u: float, m: int, scan_points: int) -> tuple[bool, float]:
    """Whether mode m bifurcates on the path at u (a sign change of g on the scan grid), and the middle of its
    first two roots' cells (the seed of a turn), NaN if it has fewer."""
    path = family.path(u)
    grid = np.linspace(path.start, path.end, stability.scan_count(abs(path.end - path.start), scan_points))
    sign, _ = family.terms(u, grid, m)
    cells = np.nonzero(sign[:-1] * sign[1:] <= 0.0)[0]
    if not cells.size:
        return False, math.nan
    seed = 0.5 * (grid[cells[0]] + grid[cells[1] + 1]) if cells.size > 1 else grid[cells[0]]
    return True, float(seed)


def locate_turn(family: Family, m: int, ua: float, ub: float, scan_points: int = stability.SCAN_POINTS,
                shrink: float = 1e-3) -> tuple[float, float]:
    """(u, λ_i) between ua and ub where mode m stops bifurcating on the path because two of its roots meet (a turn),
    from a bisection on whether it bifurcates (down to `shrink` of the bracket) and Newton's method on the turn
    system.  InputError if mode m bifurcates at both ends or at neither."""
    (has_a, seed_a), (has_b, seed_b) = presence(family, ua, m, scan_points), presence(family, ub, m, scan_points)
    if has_a == has_b:
        state = "bifurcates" if has_a else "does not bifurcate"
        raise InputError(f"mode {m} {state} on the path at both {family.name} = {family.value(ua):.6g} and "
                         f"{family.value(ub):.6g}: no boundary between them")
    inside, outside, seed = (ua, ub, seed_a) if has_a else (ub, ua, seed_b)
    while abs(outside - inside) > shrink * abs(ub - ua):
        mid = 0.5 * (inside + outside)
        has, s = presence(family, mid, m, scan_points)
        if has and np.isfinite(s):
            inside, seed = mid, s
        else:
            outside = mid
    return solve(family, "turn", (m,), inside, seed)


def codim2_curve(scene: Scene, side: str, name: str, kind: str, keys, q: str, qa: float, qb: float, u0: float,
                 lam0: float, load: float | None = None, at=(), bend: float = 2e-3) -> dict:
    """A codimension-two point, the solution (p, λ_i) of an augmented system (`augmented`: kind, keys, load) in
    p = `name`, traced as a second parameter `q` goes from qa to qb (the values `at` visited exactly) by the
    continuation's march (`continuation.march`, steps aiming for a predictor miss of `bend`), supplying its step:
    predictor from the implicit function theorem, dx/dq = -F_x⁻¹ F_q (x = (p, λ_i), `implicit_derivatives`),
    corrector the damped Newton (`solve`).  (u0, lam0): a guess at q = qa (u0 the coordinate of p).  Plain data
    (JSON)."""
    qlens = parameter(q)
    qlens.check(scene)
    fam = lambda v: Family(qlens.set(scene, v), side, name)
    if q == name:
        raise InputError(f"the second parameter must differ from the first ({name})")
    va, vb = qlens.coordinate(qa), qlens.coordinate(qb)
    last = {"x": np.array(solve(fam(qlens.value(va)), kind, keys, u0, lam0, load)), "dxdq": None}
    points = []

    def record(v, x):
        points.append({q: qlens.value(v), **fam(qlens.value(v)).point(x[0], x[1])})

    def trial(v, v_new, _members, _expected):
        if last["dxdq"] is None:            # the implicit-function predictor at the last point: F_x dx = -F_q dq
            last["dxdq"] = implicit_derivatives(qlens.set(scene, qlens.value(v)), side, name, kind, keys, last["x"],
                                                q, load, coordinate=True)
        pred = last["x"] + (v_new - v) * last["dxdq"]
        try:
            new = np.array(solve(fam(qlens.value(v_new)), kind, keys, pred[0], pred[1], load))
        except ConvergenceError:
            return Trial(np.array([False]), np.array([math.inf]), lambda: ())

        def adopt():
            last["x"], last["dxdq"] = new, None
            record(v_new, new)
            return ()
        return Trial(np.array([True]), np.array([np.max(np.abs(new - pred))]), adopt)

    def lost(_member, v):
        raise ConvergenceError(f"codim2_curve: the {kind} point of {list(np.atleast_1d(keys))} cannot be continued "
                               f"in {q} beyond {qlens.value(v):.6g}")

    record(va, last["x"])
    march(trial, va, vb, [True], [qlens.coordinate(v) for v in at], MarchSettings(bend=bend, ds=1 / 8, ds_max=1.0),
          lost)
    return {"system": kind, "keys": [int(k) for k in np.atleast_1d(keys)], "parameter": name, "along": q,
            "range": [float(qa), float(qb)], "side": side, "points": points}


def turn_curve(scene: Scene, side: str, name: str, m: int, q: str, qa: float, qb: float, bracket, at=()) -> dict:
    """The turn of mode m in p = `name` (two of its roots meeting: where it stops bifurcating on the path), located
    within `bracket` of p at q = qa (`locate_turn`) and traced to q = qb (`codim2_curve`): Fig. 7's critical
    coating t^e_c(μ^e/μ^d) or t^e_c(P̄).  Plain data (JSON)."""
    start = parameter(q).set(scene, qa)
    family = Family(start, side, name)
    u, lam = locate_turn(family, int(m), family.coordinate(bracket[0]), family.coordinate(bracket[1]))
    return codim2_curve(start, side, name, "turn", (int(m),), q, qa, qb, u, lam, at=at)


def implicit_derivatives(scene: Scene, side: str, name: str, kind: str, keys, x, q: str, load: float | None = None,
                         coordinate: bool = False) -> np.ndarray:
    """dx/dq = -F_x⁻¹ F_q at a solution x = (u, λ_i) of an augmented system in p = `name` (implicit function
    theorem): F_x by forward differences, F_q by central ones (one-sided at the edge of q's range), both on the
    residual scaled as at x.  q: a scene parameter (its value in `scene`), or "load" for the value of the control
    load of a "load" system.  d/dq per unit of q's coordinate (ln q for the moduli) if `coordinate`, else per unit
    of q."""
    family = Family(scene, side, name)
    ref = scales(family, keys, x[0], x[1])
    x = np.asarray(x, float)
    system = augmented(family, kind, keys, x[0], x[1], load, ref)
    r0 = system(x[None, :])[0]
    J = difference_jacobian(system, x, r0, 1.0, DIFF_SYSTEM)
    if q == "load":
        return -np.linalg.solve(J, np.array([0.0, -1.0]))          # F = (g, L - load): ∂F/∂load exactly
    qlens = parameter(q)
    if qlens.stepped(scene):
        raise InputError(f"{q} is stepped along this path: its sensitivity is that of the operating load (q = load)")
    v0 = qlens.coordinate(qlens.get(scene))
    h = DIFF_SYSTEM * 10.0

    def residual_at(dv):
        f = Family(qlens.set(scene, qlens.value(v0 + dv)), side, name)
        return augmented(f, kind, keys, x[0], x[1], load, ref)(x[None, :])[0]

    lo, hi = qlens.bounds
    up, down = qlens.value(v0 + h) < hi, qlens.value(v0 - h) > lo
    if up and down:
        Fq = (residual_at(h) - residual_at(-h)) / (2.0 * h)
    elif up or down:
        sign = 1.0 if up else -1.0
        Fq = (residual_at(sign * h) - r0) / (sign * h)
    else:
        raise InputError(f"{q} = {qlens.get(scene)}: no room for a difference")
    dxdq = -np.linalg.solve(J, Fq)
    if not coordinate and qlens.log:
        dxdq = dxdq / qlens.get(scene)        # d/dq = (1/q) d/d ln q
    return dxdq


def critical_coating(td: float, mu_ratio: float, P: float, electrical: str, bracket=(0.9, 0.9995),
                     xtol: float = 1e-4, gent: float = PAPER_GENT) -> float:
    """Fig. 7's critical coating t^e_c in `bracket`: where the necking interval of m = 1 along the
    voltage-controlled path at P̄ closes (`thresholds.necking_margin` = 0), the turn g = ∂g/∂λ_i = 0 of m = 1 in
    t^e (`locate_turn`: a bisection on whether m = 1 bifurcates to 1e-3 of the bracket, then the damped Newton to
    rounding, well within `xtol`).  NaN if m = 1 bifurcates at both ends of the bracket or at neither."""
    scene = Scene(Geometry(td, bracket[0]), Material(mu_ratio=mu_ratio, Gd=gent, Ge=gent),
                  Loading(control="V", P=P, side="extension"), asks=("stability",),
                  stability=StabilitySettings(modes=(1,), electrical=electrical))
    family = Family(scene, "extension", "te")
    try:
        te, _ = locate_turn(family, 1, bracket[0], bracket[1], shrink=min(1e-3, xtol))
    except InputError:
        return math.nan
    return float(te)
