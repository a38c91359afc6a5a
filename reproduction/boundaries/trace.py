"""Phase boundaries traced, not scanned (Section 4.2, Figs. 4, 6, 7).

The first bifurcation of mode m along a loading path is a root λ_c(m; p) of the impedance bifurcation function
g_m(λ_i; p) (eq. `bifurcation-equation`, `family.Family.terms`), where p is a scene parameter (`parameters`):
t^e, t^d, μ^e/μ^d or the fixed load (V̄ under pressure control, P̄ under voltage control).  Instead of a fresh
search at every p (a scan of the path and a bracketing refinement, `stability.first_root_table`), each root is
continued in p (`follow_roots`):

* predictor: the implicit derivative dλ/dp = -g_p/g_λ at the last root (g_λ from the first secant of its
  corrector, g_p by a forward difference; at the first point both by differences);
* corrector: secant iterations on g at the new p down to `xtol` in λ, every mode of the trace in one batch
  (`secant_roots`; the states of a batch do not share a step count: `impedance.step_counts`, so a root does not
  depend on the batch and agrees with the fresh search of `stability.first_root_table` to the tolerances of both);
* step: one p grid for all modes, by the continuation's march (`continuation.march`: the predictor misses by
  about `bend` in λ, so that points are dense where a curve bends; refused steps are retried shorter).  Given
  values `at` are visited exactly (the sweeps of the figures).  A parameter spanning decades (μ^e/μ^d, G) is
  continued in its logarithm (`Parameter.log`).

These are many independent scalar roots corrected in one vectorised batch (the march's members), not one system
with a factorised Jacobian; the events on them are located by the continuation's damped Newton on augmented
systems (`codim2`): a curve that cannot be continued has met another root (a turn, g = ∂g/∂λ_i = 0), and
where the first bifurcation changes mode two modes' roots are equal (a mode switch, g_a = g_b = 0; Fig. 4: the
plateau edge m = 9 -> 2, the m = 2 window's end 2 -> 3).

A continued root can stop being the first one only through events the corrector cannot see (a pair of roots
born nearer the path's start, a root entering through the start): `checks` fresh looks along the range (the
first and the last point included: a scan of the path up to each traced root) compare the traced roots with
independent ones; a new root is traced back to where it was born.  Modes `beyond` the traced ones are searched
at the same checks between the path's start and the envelope.

The limit points of the loading curve (m = 0: ∂L/∂λ_i = 0 for the control load L, P̄ at fixed V̄, V̄² at fixed
P̄) are traced the same way as fold curves (`limit_curves`; Fig. 6: P̄_max(t^d); Fig. 7: V̄_max(t^e)).

Every result is plain data (JSON) for the results store.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from reproduction.boundaries.codim2 import (
    augmented,
    codim2_curve,
    critical_coating,
    implicit_derivatives,
    locate_turn,
    presence,
    scales,
    solve,
    switch_point,
    turn_curve,
)
from reproduction.boundaries.family import LOAD_KEY, Family, load_slope
from reproduction.boundaries.parameters import (
    LOG_SCALED,
    PARAMETERS,
    SENSITIVITY_PARAMETERS,
    Parameter,
    parameter,
    parameter_bounds,
    parameter_value,
    scene_at,
)
from reproduction.continuation import MarchSettings, Trial, march
from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import radial, stability
from reproduction.scene import Scene, TraceSettings

__all__ = ["AT_BEND", "BEND", "CHECKS", "LOAD_KEY", "LOG_SCALED", "PARAMETERS", "SENSITIVITY_PARAMETERS",
           "Family", "Parameter", "RootCurve", "RootSegment", "augmented", "codim2_curve", "critical_coating",
           "follow_roots", "implicit_derivatives", "limit_curves", "load_slope", "locate_turn", "marginal",
           "parameter", "parameter_bounds", "parameter_value", "presence", "root_slopes", "scales", "scene_at",
           "secant_roots", "solve", "switch_point", "turn_curve"]

#: Predictor miss in λ_i the march aims at (the linear interpolant between points is then good to about
#: bend / 4); the largest miss accepted is `MarchSettings.accept` times it.
BEND = MarchSettings.bend
#: The predictor miss aimed at between given points (`marginal`'s `at`).
AT_BEND = 2e-3
#: Steps of the finite differences (in λ_i and in the coordinate of p): g_λ at the first root of a trace, g_p
#: for the predictor.
DIFF_LAMBDA = 1e-5
DIFF_P = 1e-6
#: Fresh searches along a trace (the first and last points included).
CHECKS = TraceSettings.checks
#: Two roots closer than this (in λ_i) are the same root.
SAME_ROOT = 1e-7


# --- root finding in λ_i at fixed p -------------------------------------------------------------------------------
def _scaled(terms, p, lam, keys, ref):
    sign, log_abs = terms(p, lam, keys)
    return sign * np.exp(log_abs - ref)


def secant_roots(terms, p, guess, keys, delta, xtol, maxiter: int = 12):
    """Roots of λ -> g_k(λ; p[k]) by secant iterations from guess[k] and guess[k] + delta[k], vectorised.

    Returns (roots, converged, g_λ, ref): g is scaled by exp(ref), its size at the guess (so that it stays finite
    at any mode), and g_λ is the slope of the first secant (between the guesses) in that scale."""
    p, guess, delta = (np.array(a, float) for a in np.broadcast_arrays(p, guess, delta))
    keys = np.broadcast_to(keys, p.shape)
    sign, ref = terms(p, guess, keys)
    exact = sign == 0.0                                    # the guess is a root to rounding
    ref = np.where(exact, 0.0, ref)
    x0, f0 = guess.copy(), sign.copy()
    x1 = guess + delta
    f1 = _scaled(terms, p, x1, keys, ref)
    g_lam = (f1 - f0) / delta
    root, ok = np.where(exact, guess, x1), exact.copy()
    stop = exact.copy()
    for _ in range(maxiter):
        live = np.nonzero(~stop)[0]
        if not live.size:
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            x2 = x1[live] - f1[live] * (x1[live] - x0[live]) / (f1[live] - f0[live])
        flat = ~np.isfinite(x2)                            # a flat secant: no convergence for that member
        stop[live[flat]] = True
        live, x2 = live[~flat], x2[~flat]
        if not live.size:
            break
        f2 = _scaled(terms, p[live], x2, keys[live], ref[live])
        x0[live], f0[live], x1[live], f1[live] = x1[live], f1[live], x2, f2
        # the next secant step, taken without evaluating at its end once it is below xtol (its error is then
        # of the order of that step times the last one)
        with np.errstate(divide="ignore", invalid="ignore"):
            nxt = np.nan_to_num(np.where(f2 == 0.0, 0.0, f2 * (x1[live] - x0[live]) / (f1[live] - f0[live])))
        root[live] = x2 - nxt
        converged = np.abs(nxt) < xtol
        ok[live[converged]] = True
        stop[live[converged]] = True
    return root, ok, g_lam, ref


def root_slopes(terms, p, lam, keys, dp):
    """dλ/dp = -g_p/g_λ at roots (p[k], lam[k]) (eq. `bifurcation-equation` differentiated), with g_λ by a
    central difference and g_p by a forward one, in one batch."""
    K = lam.size
    dl = DIFF_LAMBDA * np.maximum(1.0, np.abs(lam))
    P = np.concatenate([p, p, p + dp, p])
    L = np.concatenate([lam + dl, lam - dl, lam, lam])
    sign, log_abs = terms(P, L, np.concatenate([keys] * 4))
    f = (sign * np.exp(log_abs - np.tile(log_abs[:K], 4))).reshape(4, K)
    with np.errstate(divide="ignore", invalid="ignore"):
        return -((f[2] - f[3]) / dp) / ((f[0] - f[1]) / (2.0 * dl))


# --- continuation of the roots in p -------------------------------------------------------------------------------
@dataclass
class RootSegment:
    """Roots continued on one p grid: p (n,), lam (n, K) with NaN where a curve has ended, and the events."""

    p: list
    lam: list
    turns: list = field(default_factory=list)     # (key, p, λ) where a curve met another root and vanished
    leaves: list = field(default_factory=list)    # (key, p) where a curve left the path


def follow_roots(terms, keys, p0: float, lam0, p1: float, dp: float, bounds=None, at=(), xtol: float = 1e-10,
                 bend: float = BEND, turn=None) -> RootSegment:
    """Continue the roots lam0[k] of g_keys[k](λ; p0) from p0 to p1 on one grid (the values `at` between them
    visited exactly) by the continuation's march (`continuation.march`: steps that aim for a predictor miss of
    `bend`, refusal and retry, the minimum step), supplying its step: the implicit predictor and the secant
    corrector of every live root in one batch (module docstring); dp: the step of the forward difference in p.

    bounds(p) -> (lo, hi): the stretches of the path at p (a root outside has left the path; that curve ends).
    turn(key, p, λ) -> (p*, λ*): locates a turn when a curve cannot be continued (at the march's minimum step);
    without it that is a ConvergenceError.
    """
    keys = np.asarray(keys)
    lam = np.array(lam0, float)
    seg = RootSegment([p0], [lam.copy()])
    if p1 == p0:
        return seg
    dp = math.copysign(abs(dp), p1 - p0)
    live = np.isfinite(lam)
    slope = np.zeros(lam.size)
    if live.any():
        slope[live] = np.nan_to_num(root_slopes(terms, np.full(live.sum(), p0), lam[live], keys[live], dp))

    def trial(p, p_new, idx, expected):
        pred = lam[idx] + (p_new - p) * slope[idx]
        # the second secant point about as far as the predictor is expected to miss
        delta = np.where(slope[idx] >= 0, 1.0, -1.0) * min(bend, max(1e3 * xtol, 2.0 * expected))
        root, ok, g_lam, ref = secant_roots(terms, np.full(idx.size, p_new), pred, keys[idx], delta, xtol)

        def adopt():
            lam[idx] = root
            # the implicit predictor for the next step: dλ/dp = -g_p/g_λ (g_λ from the corrector's first secant)
            g_p = _scaled(terms, np.full(idx.size, p_new + dp), root, keys[idx], ref) / dp
            with np.errstate(divide="ignore", invalid="ignore"):
                slope[idx] = np.nan_to_num(-g_p / g_lam)
            left = idx[:0]
            if bounds is not None:
                lo, hi = bounds(p_new)
                left = idx[(root <= lo) | (root >= hi)]
                seg.leaves += [(keys[k].item(), p_new) for k in left]
                lam[left] = math.nan
            seg.p.append(p_new)
            seg.lam.append(lam.copy())
            return left
        return Trial(ok, np.abs(root - pred), adopt)

    def lost(k, p):
        """A curve that cannot be continued: a turn (two roots meeting), or a failure."""
        if turn is None:
            raise ConvergenceError(f"follow_roots: the root of {keys[k]} at p = {p} cannot be continued")
        pt, lt = turn(keys[k], p, lam[k])
        seg.turns.append((keys[k].item(), pt, lt))
        lam[k] = math.nan

    march(trial, p0, p1, live, at, MarchSettings(bend=bend), lost)
    return seg


# --- marginal curves and the first-bifurcation envelope -----------------------------------------------------------
@dataclass
class RootCurve:
    """One continued root of `key` (a mode, or LOAD_KEY for a limit point) on coordinates u ascending, with what began
    and ended it: "range" (an end of the traced range), "turn" (it met another root and vanished), "leaves" (it
    left the path), "check" (a fresh search found it, or found a root nearer the start)."""

    key: int
    u: list
    lam: list
    begins: str = "range"
    ends: str = "range"

    def covers(self, u: float) -> bool:
        return self.u[0] <= u <= self.u[-1]

    def at(self, u: float) -> float:
        """λ_i at u by linear interpolation between the traced roots (NaN outside the curve)."""
        return float(np.interp(u, self.u, self.lam)) if self.covers(u) else math.nan


def _check(family: Family, u: float, modes, lam, scan_points: int, xtol: float):
    """A fresh look at u: for each mode, a scan of g from the path's start up to the traced root (the whole path
    where none is traced), all in one batch; where the sign changes before, the new first root
    (`stability.first_root_table`).  Returns the first roots (NaN: none on the path) and the indices of the modes
    whose first root is not the traced one."""
    path = family.path(u)
    modes, lam = np.asarray(modes), np.asarray(lam, float)
    ends = np.where(np.isfinite(lam), lam, path.end)
    grids = []
    for e, traced in zip(ends, np.isfinite(lam)):
        g = path.start + (e - path.start) * np.linspace(0.0, 1.0, stability.scan_count(abs(e - path.start),
                                                                                       scan_points))
        # just before a traced root, so that a sign change next to it is seen
        grids.append(np.append(g[:-1], e - 1e-6 * (e - path.start)) if traced else g)
    sizes = [g.size for g in grids]
    sign, _ = family.terms(u, np.concatenate(grids), np.repeat(modes, sizes))
    changes = [k for k, sk in enumerate(np.split(sign, np.cumsum(sizes)[:-1])) if np.any(sk[:-1] * sk[1:] <= 0.0)]
    out, new = lam.copy(), []
    if changes:
        fresh = stability.first_root_table([path], modes[changes], family.electrical, scan_points, xtol,
                                           family.steps_per_decay)[0]
        for k, root in zip(changes, fresh):
            if np.isfinite(root) and not (np.isfinite(lam[k]) and abs(root - lam[k]) <= SAME_ROOT):
                out[k], new = root, new + [k]
    return out, new


def _bounds(family: Family, u: float):
    lo, hi = sorted((family.path(u).start, family.path(u).end))
    return lambda _u: (lo, hi)


def _trace_curves(family: Family, keys, lam, ua: float, ub: float, at, xtol: float, bend: float, checks: int,
                    fresh, progress=None):
    """Continue the roots lam[k] of keys[k] from ua to ub (`follow_roots`), with `checks` fresh looks along the range
    (`fresh(u, lam) -> (roots, indices of new ones)`); a new root is traced back to where it began.  Returns the
    curves, the turns [(key, u, λ)] and the checks [(u, keys of new roots)]."""
    keys = np.asarray(keys)
    lam = np.array(lam, float)
    marks = np.linspace(ua, ub, max(2, checks))
    turn = lambda key, u, l: solve(family, "turn", (key,), u, l)
    current = {k: RootCurve(int(keys[k]), [float(ua)], [float(lam[k])]) for k in np.nonzero(np.isfinite(lam))[0]}
    done, turns, checks = [], [], []

    def close(k, how):
        br = current.pop(k)
        br.ends = how
        done.append(br)

    for c0, c1 in zip(marks[:-1], marks[1:]):
        seg = follow_roots(family.terms, keys, c0, lam, c1, DIFF_P, _bounds(family, c0), at, xtol, bend, turn)
        U, L = np.array(seg.p), np.array(seg.lam)
        for k, br in current.items():
            live = np.isfinite(L[1:, k])
            br.u += U[1:][live].tolist()
            br.lam += L[1:, k][live].tolist()
        for key, ut, lt in seg.turns:
            k = next(k for k in current if current[k].key == key and not math.isnan(lt))
            current[k].u.append(ut), current[k].lam.append(lt)
            close(k, "turn")
            turns.append((key, ut, lt))
        for key, _ in seg.leaves:
            close(next(k for k in current if current[k].key == key), "leaves")
        lam = np.array([current[k].lam[-1] if k in current and current[k].u[-1] == c1 else math.nan
                        for k in range(keys.size)])
        found, new = fresh(c1, lam)
        checks.append((float(c1), [int(keys[k]) for k in new]))
        for k in new:
            # a root nearer the start than the traced one, or the first where none was: traced back to its birth
            back = follow_roots(family.terms, keys[k:k + 1], c1, found[k:k + 1], c0, DIFF_P, _bounds(family, c1), at,
                                xtol, bend, turn)
            pts = [(u, l) for u, l in zip(back.p, np.array(back.lam)[:, 0]) if np.isfinite(l)][::-1]
            born = RootCurve(int(keys[k]), [u for u, _ in pts], [l for _, l in pts], begins="check")
            if back.turns:
                _, ut, lt = back.turns[0]
                born.u.insert(0, ut), born.lam.insert(0, lt)
                born.begins = "turn"
                turns.append((int(keys[k]), ut, lt))
            if k in current:
                close(k, "check")
            current[k] = born
            lam[k] = found[k]
        if progress is not None:
            progress(f"{family.name} = {family.value(c1):.6g}")
    return sorted(done + list(current.values()), key=lambda br: (br.key, br.u[0])), turns, checks


def marginal(scene: Scene, side: str, name: str, a: float, b: float, modes=None, beyond=None, at=(),
             xtol: float | None = None, bend: float | None = None, checks: int = CHECKS, follow_beyond: bool = True,
             progress=None) -> dict:
    """The marginal curves λ_c(m; p) of every mode over p = `name` from a to b on one side of the scene's loading,
    traced (module docstring): the curves, the first-bifurcation envelope with its mode switches located, the
    jumps of the envelope (a curve ending), the turns.

    `modes` (default the scene's) are traced; `beyond` (default the scene's) are searched at the fresh checks
    between the path's start and the envelope ("beyond_first": the earliest of them where one comes first), and,
    if `follow_beyond`, those that come first are traced too.  `at`: values of p visited exactly (the steps between
    them then aim at AT_BEND, only so that the corrector converges: the given points carry the curve; otherwise at
    BEND, placing the points); `progress(note)` after each stretch between checks.  Plain data (JSON)."""
    st = scene.stability
    family = Family(scene, side, name)
    xtol = st.xtol if xtol is None else xtol
    bend = (AT_BEND if len(at) else BEND) if bend is None else bend
    ua, ub = family.coordinate(a), family.coordinate(b)
    if not ua != ub:
        raise InputError(f"the range of {name} must have two different ends, got {a}:{b}")
    family.at(ub)                                       # the far end is valid too
    traced = sorted(int(m) for m in (st.modes if modes is None else modes))
    beyond = sorted(int(m) for m in (st.beyond if beyond is None else beyond) if int(m) not in traced)
    at_u = [family.coordinate(v) for v in at]
    curves, turns, looked, todo = [], [], [], traced
    while todo:
        found = _traced(family, np.array(todo), ua, ub, at_u, xtol, bend, checks, progress)
        curves, turns = sorted(curves + found[0], key=lambda br: (br.key, br.u[0])), turns + found[1]
        looked = looked or found[2]
        envelope, switches, jumps = _envelope(family, curves)
        earlier = _earlier_beyond(family, [ua] + [u for u, _ in looked], envelope, beyond)
        todo = sorted({m for first in earlier for m in first["modes"]}) if follow_beyond else []
        traced, beyond = sorted(traced + todo), [m for m in beyond if m not in todo]
    return {"parameter": name, "range": [float(a), float(b)], "side": side, "electrical": family.electrical,
            "modes": traced, "beyond": beyond, "beyond_first": [{k: v for k, v in e.items() if k != "modes"}
                                                                for e in earlier],
            "envelope": envelope, "switches": switches, "jumps": jumps,
            "turns": [family.point(u, l, m=key) for key, u, l in turns],
            "curves": [{"m": br.key, "begins": br.begins, "ends": br.ends,
                        "points": [{name: family.value(u), "lambda_i": l} for u, l in zip(br.u, br.lam)]}
                       for br in curves],
            "checks": [{name: family.value(u), "new_roots": new} for u, new in looked],
            "critical_is_largest_mode": any(e["m"] == max(traced) for e in envelope),
            "evaluations": family.evaluations}


def _traced(family: Family, modes, ua, ub, at_u, xtol, bend, checks, progress):
    """(curves, turns, checks) of `modes` traced from ua to ub (`_trace_curves` from a fresh search at ua)."""
    st = family.scene.stability
    lam = stability.first_root_table([family.path(ua)], modes, family.electrical, st.scan_points, xtol,
                                     family.steps_per_decay)[0]
    return _trace_curves(family, modes, lam, ua, ub, at_u, xtol, bend, checks,
                         lambda u, l: _check(family, u, modes, l, st.scan_points, xtol), progress)


def _earlier_beyond(family: Family, where, envelope, beyond) -> list[dict]:
    """Where modes of `beyond` bifurcate before the envelope, at the coordinates `where` (the checks of a trace;
    the whole path where the envelope has no point), each searched to 1e-6 on that part of the path as
    `thresholds.first_over_more_modes` does: [{p, "m", "lambda_i", "modes"}] with the earliest mode and all
    those that come first."""
    out = []
    for u in where if beyond else ():
        path = family.path(u)
        first = [e["lambda_i"] for e in envelope if e[family.name] == family.value(u)]
        short = dataclasses.replace(path, end=first[0]) if first else path
        roots = stability.first_root_table([short], beyond, family.electrical, 9, 1e-6, family.steps_per_decay)[0]
        if np.isfinite(roots).any():
            k = int(np.nanargmin(family.direction * roots))
            out.append({family.name: family.value(u), "m": int(beyond[k]), "lambda_i": float(roots[k]),
                        "modes": [m for m, r in zip(beyond, roots) if np.isfinite(r)]})
    return out


def _first(curves, u: float, direction: float):
    """Index of the curve whose root comes first along the path at u (None if none covers u)."""
    values = [direction * br.at(u) if br.covers(u) else math.inf for br in curves]
    k = int(np.argmin(values))
    return None if not np.isfinite(values[k]) else k


def _envelope(family: Family, curves: list[RootCurve]):
    """The first bifurcation along the path as p varies: (points, switches, jumps).  Between traced points the
    order of the curves is read off their interpolants; where the first branch changes, the switch is located
    by `switch_point` (two modes' roots equal), or it is a jump (a curve ending or beginning)."""
    name, d = family.name, family.direction
    grid = sorted({u for br in curves for u in br.u})
    first = [_first(curves, u, d) for u in grid]
    points, switches, jumps = [], [], []
    for j, u in enumerate(grid):
        k = first[j]
        if j > 0 and k != first[j - 1] and first[j - 1] is not None and k is not None:
            a, b, u0 = curves[first[j - 1]], curves[k], grid[j - 1]
            if a.covers(u) and b.covers(u0) and a.key != b.key:
                for uc, lc, ka, kb in _switches(family, curves, first[j - 1], k, u0, u):
                    points += [family.point(uc, lc, m=ka), family.point(uc, lc, m=kb)]
                    switches.append({name: family.value(uc), "from": ka, "to": kb, "lambda_i": lc})
            else:
                uj = a.u[-1] if not a.covers(u) else b.u[0]
                jumps.append({name: family.value(uj), "from": a.key, "to": b.key, "lambda_from": a.at(uj),
                              "lambda_to": b.at(uj)})
        if k is not None and u in curves[k].u:
            points.append(family.point(u, curves[k].lam[curves[k].u.index(u)], m=curves[k].key))
    points.sort(key=lambda e: family.coordinate(e[name]))
    return points, switches, jumps


def _switches(family: Family, curves: list[RootCurve], ia: int, ib: int, u0: float, u1: float, depth: int = 0):
    """The switches of the envelope from curve ia (first at u0) to curve ib (first at u1): the crossing of the
    two (`switch_point`, seeded by their interpolants), and, if at that point a third curve's root (corrected
    there) comes first, the crossings from ia to it and from it to ib.  [(u, λ_i, from, to)]."""
    a, b = curves[ia], curves[ib]
    da, db = a.at(u0) - b.at(u0), a.at(u1) - b.at(u1)
    us = u0 + (u1 - u0) * da / (da - db)
    uc, lc = switch_point(family, a.key, b.key, us, a.at(us))
    others = [i for i, br in enumerate(curves) if i not in (ia, ib) and br.covers(uc) and br.key != a.key
              and br.key != b.key]
    if others and depth < 8:
        guess = np.array([curves[i].at(uc) for i in others])
        keys = np.array([curves[i].key for i in others])
        roots, ok, _, _ = secant_roots(family.terms, np.full(keys.size, uc), guess, keys, np.full(keys.size, 1e-6),
                                       1e-12)
        ahead = family.direction * (roots - lc) < -SAME_ROOT
        if np.any(ok & ahead):
            ic = others[int(np.argmin(np.where(ok & ahead, family.direction * roots, np.inf)))]
            return (_switches(family, curves, ia, ic, u0, uc, depth + 1)
                    + _switches(family, curves, ic, ib, uc, u1, depth + 1))
    return [(uc, lc, a.key, b.key)]


# --- limit points of the loading curve (m = 0) --------------------------------------------------------------------
def _limit_points(family: Family, u: float):
    """The limit points of the loading curve on the family's path at u: (λ_i array, kinds)."""
    s = family.at(u)
    ld, n, path = s.loading, s.numerics.quadrature_points, family.path(u)
    found = (radial.pressure_limit_points(ld.V, s.geometry, s.material, ld.lambda_range, n) if ld.control == "P"
             else radial.voltage_limit_points(ld.P, s.geometry, s.material, ld.lambda_range, n))
    lo, hi = sorted((path.start, path.end))
    on = [lp for lp in found if lo < lp.lambda_i < hi]
    return np.array([lp.lambda_i for lp in on]), [lp.kind for lp in on]


def limit_curves(scene: Scene, side: str, name: str, a: float, b: float, at=(), xtol: float = 1e-12,
                 bend: float = BEND, checks: int = CHECKS) -> dict:
    """The limit points of the loading curve on one side (∂L/∂λ_i = 0: P̄_max at fixed V̄, V̄_max at fixed P̄;
    the m = 0 bifurcations) traced over p = `name` from a to b, with the turns where a maximum and a minimum meet (the
    snap-through disappears).  Plain data (JSON)."""
    family = Family(scene, side, name)
    ua, ub = family.coordinate(a), family.coordinate(b)
    if not ua != ub:
        raise InputError(f"the range of {name} must have two different ends, got {a}:{b}")
    family.at(ub)
    lam, kinds = _limit_points(family, ua)

    def fresh(u, traced):
        now, _ = _limit_points(family, u)
        out = traced.copy()
        for k in np.nonzero(np.isfinite(traced))[0]:
            near = now[np.abs(now - traced[k]) < 1e-6] if now.size else now
            if not near.size:
                out[k] = math.nan          # not confirmed: a turn or an exit was missed
        return out, []

    curves, turns, _ = _trace_curves(family, np.full(lam.size, LOAD_KEY), lam, ua, ub,
                                     [family.coordinate(v) for v in at], xtol, bend, checks, fresh)
    kind_of = {id(br): kinds[k] for k, br in enumerate(sorted(curves, key=lambda br: br.lam[0]))}
    return {"parameter": name, "range": [float(a), float(b)], "side": side,
            "curves": [{"kind": kind_of.get(id(br), "limit point"), "begins": br.begins, "ends": br.ends,
                        "points": [family.point(u, l) for u, l in zip(br.u, br.lam)]} for br in curves],
            "turns": [family.point(u, l) for _, u, l in turns]}
