"""Phase boundaries traced, not scanned (Section 4.2, Figs. 4, 6, 7).

The first bifurcation of mode m along a loading path is a root λ_c(m; p) of the impedance bifurcation function
g_m(λ_i; p) (eq. `bifurcation-equation`, `impedance.bifurcation_terms`), where p is a scene parameter: t^e, t^d,
μ^e/μ^d or the fixed load (V̄ under pressure control, P̄ under voltage control).  Instead of a fresh search at
every p (a scan of the path and a bracketing refinement, `stability.first_root_table`), each root is continued
in p:

* predictor: the implicit derivative dλ/dp = -g_p/g_λ at the last root (g_λ from the first secant of its
  corrector, g_p by a forward difference; at the first point both by differences);
* corrector: secant iterations on g at the new p down to `xtol` in λ, every mode of the trace in one batch (the
  states of a batch do not share a step count: `impedance.step_counts`, so a root does not depend on the batch
  and agrees with the fresh search of `stability.first_root_table` to the tolerances of both);
* step: one p grid for all modes, adapted so that the predictor misses by about `bend` in λ, so that points
  are dense where a curve bends.  Given values `at` are visited exactly (the sweeps of the figures).
  A parameter spanning decades (μ^e/μ^d, G) is continued in its logarithm (`Family.coordinate`).

A continued root can stop being the first one only through events the corrector cannot see (a pair of roots
born nearer the path's start, a root entering through the start): `checks` fresh looks along the range (the
first and the last point included: a scan of the path up to each traced root) compare the traced roots with
independent ones; a new root is traced back to where it was born.  Modes `beyond` the traced ones are searched
at the same checks between the path's start and the envelope.

Events are located by Newton's method on augmented systems in (λ_i, p) (finite-difference Jacobians):

* mode switch: g_a = g_b = 0, where two modes bifurcate at the same stretch: the first-bifurcation envelope
  changes mode there (Fig. 4: the plateau edge m = 9 -> 2, the m = 2 window's end 2 -> 3);
* turn: g = ∂g/∂λ_i = 0, where two roots of one mode meet and vanish (Fig. 7: the critical coating t^e_c, where
  the necking interval of m = 1 closes);
* limit point (m = 0): ∂L/∂λ_i = 0 for the control load L (P̄ at fixed V̄, V̄² at fixed P̄): the snap-through,
  traced in p as a fold curve (Fig. 6: P̄_max(t^d); Fig. 7: V̄_max(t^e)).

A codimension-two point is one of these systems solved for (λ_i, p) at the other parameters given, and traced as
a curve in a second parameter q (`codim2_curve`): Fig. 7's t^e_c(μ^e/μ^d) and t^e_c(P̄).

Every result is plain data (JSON) for the results store.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from reproduction.physics import controls, radial, stability
from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import MU_RATIO_RANGE, Scene
from reproduction.store import Store, label_of

#: Scene parameters a boundary can be traced in, and how each is written on the command line.
PARAMETERS = {"te": "te", "td": "td", "mu_ratio": "mu-ratio", "V": "V", "P": "P"}
#: Parameters a sensitivity is taken to, beyond those: the Gent parameter G^d = G^e.
SENSITIVITY_PARAMETERS = ("te", "td", "mu_ratio", "V", "P", "gent")
#: Predictor miss in λ_i the step control aims at (the linear interpolant between points is then good to about
#: bend / 4), and the largest miss accepted.
BEND = 5e-4
ACCEPT = 8.0
#: The predictor miss aimed at between given points (`marginal`'s `at`).
AT_BEND = 2e-3
#: Steps of the finite differences (in λ_i and in the coordinate of p): g_λ at the first root of a trace, g_p
#: for the predictor, and the Jacobians of the augmented systems.
DIFF_LAMBDA = 1e-5
DIFF_P = 1e-6
DIFF_SYSTEM = 1e-5
#: Fresh searches along a trace (the first and last points included).
CHECKS = 3
#: Two roots closer than this (in λ_i) are the same root.
SAME_ROOT = 1e-7


# --- scene parameters --------------------------------------------------------------------------------------
def parameter_value(scene: Scene, name: str) -> float:
    """The value of parameter `name` in the scene."""
    if name in ("te", "td"):
        return getattr(scene.geometry, name)
    if name == "mu_ratio":
        return scene.material.mu_ratio
    if name in ("V", "P"):
        return getattr(scene.loading, name)
    if name == "gent":
        if scene.material.Gd != scene.material.Ge:
            raise InputError("gent: G^d and G^e differ in this scene; the parameter gent sets both")
        return scene.material.Gd
    raise InputError(f"unknown parameter {name!r}: expected one of {', '.join(SENSITIVITY_PARAMETERS)}")


def scene_at(scene: Scene, name: str, value: float) -> Scene:
    """The scene with one parameter set to `value` (validated like any scene: a value outside the parameter's
    range is an InputError)."""
    value = float(value)
    if name in ("te", "td"):
        return scene.replace(geometry={name: value})
    if name == "mu_ratio":
        return scene.replace(material={"mu_ratio": value})
    if name in ("V", "P"):
        if (name == "V") != (scene.loading.control == "P"):
            raise InputError(f"{name} is stepped along this path (control {scene.loading.control}): trace the fixed "
                             "load instead (V̄ under pressure control, P̄ under voltage control)")
        return scene.replace(loading={name: value})
    if name == "gent":
        return scene.replace(material={"Gd": value, "Ge": value})
    raise InputError(f"unknown parameter {name!r}: expected one of {', '.join(SENSITIVITY_PARAMETERS)}")


def parameter_bounds(name: str) -> tuple[float, float]:
    """The open interval a parameter may take (the scene's validation)."""
    return {"te": (0.0, 1.0), "td": (0.0, 1.0), "mu_ratio": MU_RATIO_RANGE, "V": (0.0, math.inf),
            "P": (-math.inf, math.inf), "gent": (0.0, math.inf)}[name]


# --- the family of paths and its functions ---------------------------------------------------------------------
#: Parameters continued in ln p (the moduli, over decades), the others in p itself.
LOG_SCALED = ("mu_ratio", "gent")
#: The key of the loading curve's slope ∂L/∂λ_i among the mode numbers of `Family.terms` (its roots are the
#: limit points, the m = 0 bifurcations).
LOAD = -1


@dataclass
class Family:
    """The loading paths of a scene on one side as one parameter p varies.  Its functions take the coordinate
    u of p (ln p for the moduli, p itself otherwise: `value`, `coordinate`); it counts the states it evaluates."""

    scene: Scene
    side: str
    name: str
    electrical: str = ""
    steps_per_decay: float = 0.0
    evaluations: int = 0
    _paths: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.side not in ("compression", "extension") or (self.scene.loading.control == "V"
                                                              and self.side != "extension"):
            raise InputError(f"side {self.side!r}: a path is followed in compression or extension, and a "
                             "voltage-controlled path only inflates (side extension)")
        if not controls.is_paper_control(self.scene.loading):
            raise InputError("tracing follows the paper's paths: pressure control at a fixed voltage or voltage "
                             "control at a fixed pressure (no charge, gas or volume control)")
        scene_at(self.scene, self.name, parameter_value(self.scene, self.name))    # the name is traceable here
        self.electrical = self.electrical or self.scene.stability.electrical
        self.steps_per_decay = self.steps_per_decay or self.scene.stability.steps_per_decay

    def value(self, u: float) -> float:
        return math.exp(u) if self.name in LOG_SCALED else float(u)

    def coordinate(self, value: float) -> float:
        if self.name in LOG_SCALED:
            if not value > 0.0:
                raise InputError(f"{self.name} = {value} must be positive (a modulus)")
            return math.log(value)
        return float(value)

    def check(self, *values: float) -> None:
        """InputError unless every value gives a valid scene."""
        for v in values:
            self.at(self.coordinate(v))

    def at(self, u: float) -> Scene:
        return scene_at(self.scene, self.name, self.value(u))

    def path(self, u: float) -> stability.LoadingPath:
        """The loading path at coordinate u (kept: the path's start is an equilibrium solve)."""
        key = float(u)
        if key not in self._paths:
            s = self.at(key)
            ld = s.loading
            self._paths[key] = stability.loading_path(s.geometry, s.material, ld.control, ld.fixed, self.side,
                                                      ld.lambda_range, s.numerics.quadrature_points)
        return self._paths[key]

    def probe(self, u: float) -> stability.LoadingPath:
        """The states of the family at coordinate u for given stretches (start and end not needed: not solved)."""
        s = self.at(u)
        return stability.LoadingPath(s.geometry, s.material, s.loading.control, s.loading.fixed, math.nan,
                                     math.nan, s.numerics.quadrature_points)

    @property
    def direction(self) -> float:
        """+1 if λ_i grows along the path (extension), -1 in compression: the first root is the least
        direction * λ_i."""
        return -1.0 if self.side == "compression" else 1.0

    def terms(self, u, lam, key):
        """(sign, log|.|) at coordinates u[k], stretches lam[k] (arrays that broadcast, flattened): of the
        bifurcation function of mode key[k] >= 0 (`stability.path_terms`, one batch), or for key[k] = LOAD of the
        slope ∂L/∂λ_i of the control load (`load_slope`)."""
        u, lam, key = (np.atleast_1d(a).ravel() for a in np.broadcast_arrays(np.asarray(u, float),
                                                                              np.asarray(lam, float),
                                                                              np.asarray(key)))
        sign, log_abs = np.empty(u.size), np.empty(u.size)
        modes = key >= 0
        if modes.any():
            values, which = np.unique(u[modes], return_inverse=True)
            self.evaluations += int(modes.sum())
            sign[modes], log_abs[modes] = stability.path_terms([self.probe(v) for v in values], which, lam[modes],
                                                               key[modes], self.electrical, self.steps_per_decay)
        for v in np.unique(u[~modes]):
            k = ~modes & (u == v)
            slope = load_slope(self.at(v), lam[k])
            with np.errstate(divide="ignore"):
                sign[k], log_abs[k] = np.sign(slope), np.log(np.abs(slope))
        return sign, log_abs

    def loads(self, u, lam) -> tuple[np.ndarray, np.ndarray]:
        """(P̄, V̄) at the stretches lam on the paths at coordinates u."""
        u, lam = np.broadcast_arrays(np.asarray(u, float), np.asarray(lam, float))
        P, V = np.empty(u.shape), np.empty(u.shape)
        for v in np.unique(u):
            k = u == v
            P[k], V[k] = self.probe(v).loads(lam[k])
        return P, V


def load_slope(scene: Scene, lam) -> np.ndarray:
    """∂L/∂λ_i of the control load along the loading curve (P̄ at fixed V̄ under control P, V̄² at fixed P̄ under
    control V; eq. `boundary-condition`), exact to rounding by the complex step."""
    g, mat, ld, n = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    z = np.asarray(lam, complex) + 1j * 1e-30
    P_mech, c = radial.pressure_terms(z, g, mat, n)
    load = P_mech - ld.V**2 * c if ld.control == "P" else (P_mech - ld.P) / c
    return np.imag(load) / 1e-30


# --- root finding in λ_i at fixed p ----------------------------------------------------------------------------------
def _scaled(terms, p, lam, keys, ref):
    sign, log_abs = terms(p, lam, keys)
    return sign * np.exp(log_abs - ref)


def correct(terms, p, guess, keys, delta, xtol, maxiter: int = 12):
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


def slopes(terms, p, lam, keys, dp):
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


# --- Newton on augmented systems ---------------------------------------------------------------------------------
#: An augmented system is solved when its residual is below this (its functions are scaled to about 1 at
#: SCALE_OFFSET from a root, so the error in λ_i is then about 1e-15): the step count of the impedance
#: integration, an integer, makes g piecewise smooth at the 1e-12 level, where Newton's steps stall.
RESIDUAL = 1e-12


def newton(residual: Callable, x0, scale, xtol, maxiter: int = 30):
    """x with residual(x) = 0 for an n-vector x (n = len(x0)), by Newton's method with a forward-difference
    Jacobian (steps DIFF_SYSTEM * scale) and a halving line search on |residual|.  residual takes a batch of
    points, (k, n) -> (k, n), so that the Jacobian's n points cost one evaluation; `scale`: the size of each
    unknown.  Converged when the Newton step is below xtol * scale in every unknown, or the residual below
    RESIDUAL."""
    x = np.array(x0, float)
    scale = np.asarray(scale, float)
    steps = np.diag(DIFF_SYSTEM * scale)

    def safe(X):
        try:
            return np.asarray(residual(X), float)
        except InputError:                          # outside a parameter's range: a step back
            return np.full(X.shape, np.inf)

    r = safe(x[None, :])[0]
    for _ in range(maxiter):
        J = ((safe(x[None, :] + steps) - r[None, :]) / np.diag(steps)[:, None]).T
        try:
            dx = -np.linalg.solve(J, r)
        except np.linalg.LinAlgError:
            raise ConvergenceError(f"newton: singular Jacobian at x = {x.tolist()}") from None
        t, norm = 1.0, np.linalg.norm(r)
        while True:
            trial = x + t * dx
            rt = safe(trial[None, :])[0]
            if np.all(np.isfinite(rt)) and (np.linalg.norm(rt) < norm or t < 1e-3):
                break
            t *= 0.5
        x, r = trial, rt
        if not np.all(np.isfinite(r)):
            raise ConvergenceError(f"newton: left the admissible range at x = {x.tolist()}")
        if np.all(np.abs(t * dx) <= xtol * scale) or np.max(np.abs(r)) <= RESIDUAL:
            return x
    raise ConvergenceError(f"newton: no convergence after {maxiter} steps, x = {x.tolist()}, residual "
                           f"{r.tolist()}")


#: The augmented systems in (u, λ_i): "common" (every key's function vanishes: two modes for a switch, a mode and
#: LOAD for a root at the limit point), "turn" (a mode's function and its λ_i-derivative), "load" (a mode's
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
    """(u, λ_i) solving the augmented system `kind` (`augmented`) by Newton's method from (u0, lam0)."""
    u, lam = newton(augmented(family, kind, keys, u0, lam0, load), (u0, lam0), (1.0, 1.0), xtol)
    return float(u), float(lam)


def switch_point(family: Family, ma: int, mb: int, u0: float, lam0: float) -> tuple[float, float]:
    """(u, λ_i) where modes ma and mb bifurcate at the same stretch (g_ma = g_mb = 0), from (u0, lam0)."""
    return solve(family, "common", (ma, mb), u0, lam0)


# --- continuation ---------------------------------------------------------------------------------------------------------
@dataclass
class Segment:
    """Roots continued on one p grid: p (n,), lam (n, K) with NaN where a curve has ended, and the events."""

    p: list
    lam: list
    turns: list = field(default_factory=list)     # (key, p, λ) where a curve met another root and vanished
    leaves: list = field(default_factory=list)    # (key, p) where a curve left the path


def follow(terms, keys, p0: float, lam0, p1: float, dp: float, bounds=None, at=(), xtol: float = 1e-10,
           bend: float = BEND, turn=None) -> Segment:
    """Continue the roots lam0[k] of g_keys[k](λ; p0) from p0 to p1 on one grid (the values `at` between them
    visited exactly), with the implicit predictor and a secant corrector (module docstring); dp: the step of the
    forward difference in p.  Steps grow or shrink so that the predictor misses by about `bend`; a step whose
    corrector fails or misses by more than ACCEPT * bend is made again, shorter.

    bounds(p) -> (lo, hi): the stretches of the path at p (a root outside has left the path; that curve ends).
    turn(key, p, λ) -> (p*, λ*): locates a turn when a curve cannot be continued (steps below 1e-6 of the
    range); without it that is a ConvergenceError.
    """
    keys = np.asarray(keys)
    lam = np.array(lam0, float)
    span = p1 - p0
    seg = Segment([p0], [lam.copy()])
    if span == 0.0:
        return seg
    sense = math.copysign(1.0, span)
    stops = sorted({float(a) for a in at if sense * (a - p0) > 0 and sense * (p1 - a) >= 0} | {float(p1)},
                   key=lambda a: sense * a)
    dp = sense * abs(dp)
    live = np.isfinite(lam)
    slope = np.zeros(lam.size)
    if live.any():
        slope[live] = np.nan_to_num(slopes(terms, np.full(live.sum(), p0), lam[live], keys[live], dp))
    h, h_min = abs(span) / 16.0, 1e-6 * abs(span)
    p, last_miss, last_step = p0, bend, h
    while stops and np.isfinite(lam).any():
        idx = np.nonzero(np.isfinite(lam))[0]
        target = stops[0]
        # within a hair of the target: step onto it (no step of rounding size)
        step = abs(target - p) if h >= abs(target - p) - 1e-9 * abs(span) else h
        p_new = target if step == abs(target - p) else p + sense * step
        pred = lam[idx] + (p_new - p) * slope[idx]
        # the second secant point about as far as the predictor is expected to miss (it scales like the step²)
        expected = min(bend, max(1e3 * xtol, 2.0 * last_miss * (step / last_step) ** 2))
        delta = np.where(slope[idx] >= 0, 1.0, -1.0) * expected
        root, ok, g_lam, ref = correct(terms, np.full(idx.size, p_new), pred, keys[idx], delta, xtol)
        miss = np.abs(root - pred)
        good = ok & (miss <= ACCEPT * bend)
        if not good.all():
            if step > h_min:
                h = step / 4.0 if not ok.all() else step * max(0.2, 0.9 * math.sqrt(bend / miss.max()))
                continue
            # the curves that cannot be continued: a turn (two roots meeting) or a failure
            for k in idx[~good]:
                if turn is None:
                    raise ConvergenceError(f"follow: the root of {keys[k]} at p = {p} cannot be continued")
                pt, lt = turn(keys[k], p, lam[k])
                seg.turns.append((keys[k].item(), pt, lt))
                lam[k] = math.nan
            h = abs(span) / 64.0
            continue
        new = lam.copy()
        new[idx] = root
        # the implicit predictor for the next step: dλ/dp = -g_p/g_λ (g_λ from the corrector's first secant)
        g_p = _scaled(terms, np.full(idx.size, p_new + dp), root, keys[idx], ref) / dp
        with np.errstate(divide="ignore", invalid="ignore"):
            slope[idx] = np.nan_to_num(-g_p / g_lam)
        if bounds is not None:
            lo, hi = bounds(p_new)
            for k in idx[(root <= lo) | (root >= hi)]:
                seg.leaves.append((keys[k].item(), p_new))
                new[k] = math.nan
        lam, p = new, p_new
        seg.p.append(p)
        seg.lam.append(lam.copy())
        if p == target:
            stops.pop(0)
        worst = max(float(miss.max()), 1e-3 * bend)
        last_miss, last_step = worst, step
        h = min(abs(span) / 4.0, step * min(2.0, 0.9 * math.sqrt(bend / worst)))
    return seg


# --- marginal curves and the first-bifurcation envelope --------------------------------------------------------------
@dataclass
class Branch:
    """One continued root of `key` (a mode, or LOAD for a limit point) on coordinates u ascending, with what began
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
        """λ_i at u by linear interpolation between the traced roots (NaN outside the branch)."""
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


def _trace_branches(family: Family, keys, lam, ua: float, ub: float, at, xtol: float, bend: float, checks: int,
                    fresh, progress=None):
    """Continue the roots lam[k] of keys[k] from ua to ub (`follow`), with `checks` fresh looks along the range
    (`fresh(u, lam) -> (roots, indices of new ones)`); a new root is traced back to where it began.  Returns the
    branches, the turns [(key, u, λ)] and the checks [(u, keys of new roots)]."""
    keys = np.asarray(keys)
    lam = np.array(lam, float)
    marks = np.linspace(ua, ub, max(2, checks))
    turn = lambda key, u, l: solve(family, "turn", (key,), u, l)
    current = {k: Branch(int(keys[k]), [float(ua)], [float(lam[k])]) for k in np.nonzero(np.isfinite(lam))[0]}
    done, turns, checks = [], [], []

    def close(k, how):
        br = current.pop(k)
        br.ends = how
        done.append(br)

    for c0, c1 in zip(marks[:-1], marks[1:]):
        seg = follow(family.terms, keys, c0, lam, c1, DIFF_P, _bounds(family, c0), at, xtol, bend, turn)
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
            back = follow(family.terms, keys[k:k + 1], c1, found[k:k + 1], c0, DIFF_P, _bounds(family, c1), at, xtol,
                          bend, turn)
            pts = [(u, l) for u, l in zip(back.p, np.array(back.lam)[:, 0]) if np.isfinite(l)][::-1]
            born = Branch(int(keys[k]), [u for u, _ in pts], [l for _, l in pts], begins="check")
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


def _point(family: Family, u: float, lam: float, **extra) -> dict:
    P, V = family.loads(np.array([u]), np.array([lam]))
    return {family.name: family.value(u), **extra, "lambda_i": float(lam), "P": float(P[0]), "V": float(V[0])}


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
    branches, turns, looked, todo = [], [], [], traced
    while todo:
        found = _traced(family, np.array(todo), ua, ub, at_u, xtol, bend, checks, progress)
        branches, turns = sorted(branches + found[0], key=lambda br: (br.key, br.u[0])), turns + found[1]
        looked = looked or found[2]
        envelope, switches, jumps = _envelope(family, branches)
        earlier = _earlier_beyond(family, [ua] + [u for u, _ in looked], envelope, beyond)
        todo = sorted({m for first in earlier for m in first["modes"]}) if follow_beyond else []
        traced, beyond = sorted(traced + todo), [m for m in beyond if m not in todo]
    return {"parameter": name, "range": [float(a), float(b)], "side": side, "electrical": family.electrical,
            "modes": traced, "beyond": beyond, "beyond_first": [{k: v for k, v in e.items() if k != "modes"}
                                                                for e in earlier],
            "envelope": envelope, "switches": switches, "jumps": jumps,
            "turns": [_point(family, u, l, m=key) for key, u, l in turns],
            "curves": [{"m": br.key, "begins": br.begins, "ends": br.ends,
                        "points": [{name: family.value(u), "lambda_i": l} for u, l in zip(br.u, br.lam)]}
                       for br in branches],
            "checks": [{name: family.value(u), "new_roots": new} for u, new in looked],
            "critical_is_largest_mode": any(e["m"] == max(traced) for e in envelope),
            "evaluations": family.evaluations}


def _traced(family: Family, modes, ua, ub, at_u, xtol, bend, checks, progress):
    """(branches, turns, checks) of `modes` traced from ua to ub (`_trace_branches` from a fresh search at ua)."""
    st = family.scene.stability
    lam = stability.first_root_table([family.path(ua)], modes, family.electrical, st.scan_points, xtol,
                                     family.steps_per_decay)[0]
    return _trace_branches(family, modes, lam, ua, ub, at_u, xtol, bend, checks,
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


def _first(branches, u: float, direction: float):
    """Index of the branch whose root comes first along the path at u (None if none covers u)."""
    values = [direction * br.at(u) if br.covers(u) else math.inf for br in branches]
    k = int(np.argmin(values))
    return None if not np.isfinite(values[k]) else k


def _envelope(family: Family, branches: list[Branch]):
    """The first bifurcation along the path as p varies: (points, switches, jumps).  Between traced points the
    order of the branches is read off their interpolants; where the first branch changes, the switch is located
    by `switch_point` (two modes' roots equal), or it is a jump (a branch ending or beginning)."""
    name, d = family.name, family.direction
    grid = sorted({u for br in branches for u in br.u})
    first = [_first(branches, u, d) for u in grid]
    points, switches, jumps = [], [], []
    for j, u in enumerate(grid):
        k = first[j]
        if j > 0 and k != first[j - 1] and first[j - 1] is not None and k is not None:
            a, b, u0 = branches[first[j - 1]], branches[k], grid[j - 1]
            if a.covers(u) and b.covers(u0) and a.key != b.key:
                for uc, lc, ka, kb in _crossings(family, branches, first[j - 1], k, u0, u):
                    points += [_point(family, uc, lc, m=ka), _point(family, uc, lc, m=kb)]
                    switches.append({name: family.value(uc), "from": ka, "to": kb, "lambda_i": lc})
            else:
                uj = a.u[-1] if not a.covers(u) else b.u[0]
                jumps.append({name: family.value(uj), "from": a.key, "to": b.key, "lambda_from": a.at(uj),
                              "lambda_to": b.at(uj)})
        if k is not None and u in branches[k].u:
            points.append(_point(family, u, branches[k].lam[branches[k].u.index(u)], m=branches[k].key))
    points.sort(key=lambda e: family.coordinate(e[name]))
    return points, switches, jumps


def _crossings(family: Family, branches: list[Branch], ia: int, ib: int, u0: float, u1: float, depth: int = 0):
    """The switches of the envelope from branch ia (first at u0) to branch ib (first at u1): the crossing of the
    two (`switch_point`, seeded by their interpolants), and, if at that point a third branch's root (corrected
    there) comes first, the crossings from ia to it and from it to ib.  [(u, λ_i, from, to)]."""
    a, b = branches[ia], branches[ib]
    da, db = a.at(u0) - b.at(u0), a.at(u1) - b.at(u1)
    us = u0 + (u1 - u0) * da / (da - db)
    uc, lc = switch_point(family, a.key, b.key, us, a.at(us))
    others = [i for i, br in enumerate(branches) if i not in (ia, ib) and br.covers(uc) and br.key != a.key
              and br.key != b.key]
    if others and depth < 8:
        guess = np.array([branches[i].at(uc) for i in others])
        keys = np.array([branches[i].key for i in others])
        roots, ok, _, _ = correct(family.terms, np.full(keys.size, uc), guess, keys, np.full(keys.size, 1e-6), 1e-12)
        ahead = family.direction * (roots - lc) < -SAME_ROOT
        if np.any(ok & ahead):
            ic = others[int(np.argmin(np.where(ok & ahead, family.direction * roots, np.inf)))]
            return (_crossings(family, branches, ia, ic, u0, uc, depth + 1)
                    + _crossings(family, branches, ic, ib, uc, u1, depth + 1))
    return [(uc, lc, a.key, b.key)]


# --- limit points of the loading curve (m = 0) ---------------------------------------------------------------------------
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
    """The limit points of the loading curve on one side (∂L/∂λ_i = 0: P̄_max at fixed V̄, V̄_max at fixed P̄; the
    m = 0 bifurcations) traced over p = `name` from a to b, with the turns where a maximum and a minimum meet (the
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

    branches, turns, _ = _trace_branches(family, np.full(lam.size, LOAD), lam, ua, ub,
                                      [family.coordinate(v) for v in at], xtol, bend, checks, fresh)
    kind_of = {id(br): kinds[k] for k, br in enumerate(sorted(branches, key=lambda br: br.lam[0]))}
    return {"parameter": name, "range": [float(a), float(b)], "side": side,
            "curves": [{"kind": kind_of.get(id(br), "limit point"), "begins": br.begins, "ends": br.ends,
                        "points": [_point(family, u, l) for u, l in zip(br.u, br.lam)]} for br in branches],
            "turns": [_point(family, u, l) for _, u, l in turns]}


# --- codimension-two points ---------------------------------------------------------------------------------------------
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
    p = `name`, traced as a second parameter `q` goes from qa to qb: predictor from the implicit function theorem,
    dx/dq = -F_x⁻¹ F_q (x = (p, λ_i)), corrector Newton; steps so that the predictor misses by about `bend`.
    (u0, lam0): a guess at q = qa (u0 the coordinate of p).  Plain data (JSON)."""
    fam = lambda v: Family(scene_at(scene, q, v), side, name)
    qfam = Family(scene, side, q) if q != name else None
    if qfam is None:
        raise InputError(f"the second parameter must differ from the first ({name})")
    va, vb = qfam.coordinate(qa), qfam.coordinate(qb)
    ats = sorted({qfam.coordinate(v) for v in at if min(va, vb) < qfam.coordinate(v) < max(va, vb)} | {vb},
                 key=lambda v: (v - va) * math.copysign(1.0, vb - va))
    x = np.array(solve(fam(qfam.value(va)), kind, keys, u0, lam0, load))
    points = []

    def record(v, x):
        f = fam(qfam.value(v))
        points.append({q: qfam.value(v), **_point(f, x[0], x[1])})

    record(va, x)
    v, h = va, (vb - va) / 8.0
    while ats:
        target = ats[0]
        step = target - v if abs(h) >= abs(target - v) - 1e-9 * abs(vb - va) else h
        # the implicit-function predictor: F_x dx = -F_q dq
        dxdq = implicit_derivatives(scene_at(scene, q, qfam.value(v)), side, name, kind, keys, x, q, load,
                                    coordinate=True)
        pred = x + step * dxdq
        try:
            new = np.array(solve(fam(qfam.value(v + step)), kind, keys, pred[0], pred[1], load))
        except ConvergenceError:
            if abs(step) < 1e-6 * abs(vb - va):
                raise
            h = step / 4.0
            continue
        miss = float(np.max(np.abs(new - pred)))
        if miss > ACCEPT * bend and abs(step) > 1e-6 * abs(vb - va):
            h = step / 4.0
            continue
        v, x = v + step, new
        record(v, x)
        if v == target:
            ats.pop(0)
        h = step * min(2.0, 0.9 * math.sqrt(bend / max(miss, 1e-3 * bend)))
    return {"system": kind, "keys": [int(k) for k in np.atleast_1d(keys)], "parameter": name, "along": q,
            "range": [float(qa), float(qb)], "side": side, "points": points}


def turn_curve(scene: Scene, side: str, name: str, m: int, q: str, qa: float, qb: float, bracket, at=()) -> dict:
    """The turn of mode m in p = `name` (two of its roots meeting: where it stops bifurcating on the path), located
    within `bracket` of p at q = qa (`locate_turn`) and traced to q = qb (`codim2_curve`): Fig. 7's critical
    coating t^e_c(μ^e/μ^d) or t^e_c(P̄).  Plain data (JSON)."""
    start = scene_at(scene, q, qa)
    family = Family(start, side, name)
    u, lam = locate_turn(family, int(m), family.coordinate(bracket[0]), family.coordinate(bracket[1]))
    return codim2_curve(start, side, name, "turn", (int(m),), q, qa, qb, u, lam, at=at)


def jacobian(residual, x) -> tuple[np.ndarray, np.ndarray]:
    """(F(x), ∂F/∂x) of a batch residual at x by forward differences (steps DIFF_SYSTEM)."""
    x = np.asarray(x, float)
    steps = DIFF_SYSTEM * np.eye(x.size)
    r = residual(x[None, :])[0]
    return r, ((residual(x[None, :] + steps) - r[None, :]) / DIFF_SYSTEM).T


def implicit_derivatives(scene: Scene, side: str, name: str, kind: str, keys, x, q: str, load: float | None = None,
                         coordinate: bool = False) -> np.ndarray:
    """dx/dq = -F_x⁻¹ F_q at a solution x = (u, λ_i) of an augmented system in p = `name` (implicit function
    theorem): F_x by forward differences, F_q by central ones (one-sided at the edge of q's range), both on the
    residual scaled as at x.  q: a scene parameter (its value in `scene`), or "load" for the value of the control
    load of a "load" system.  d/dq per unit of q's coordinate (ln q for the moduli) if `coordinate`, else per unit
    of q."""
    family = Family(scene, side, name)
    ref = scales(family, keys, x[0], x[1])
    r0, J = jacobian(augmented(family, kind, keys, x[0], x[1], load, ref), x)
    x = np.asarray(x, float)
    if q == "load":
        return -np.linalg.solve(J, np.array([0.0, -1.0]))          # F = (g, L - load): ∂F/∂load exactly
    qfam = Family(scene, side, q) if q not in ("V", "P") or (q == "V") == (scene.loading.control == "P") else None
    if qfam is None:
        raise InputError(f"{q} is stepped along this path: its sensitivity is that of the operating load (q = load)")
    v0 = qfam.coordinate(parameter_value(scene, q))
    h = DIFF_SYSTEM * 10.0

    def residual_at(dv):
        f = Family(scene_at(scene, q, qfam.value(v0 + dv)), side, name)
        return augmented(f, kind, keys, x[0], x[1], load, ref)(x[None, :])[0]

    lo, hi = parameter_bounds(q)
    up, down = qfam.value(v0 + h) < hi, qfam.value(v0 - h) > lo
    if up and down:
        Fq = (residual_at(h) - residual_at(-h)) / (2.0 * h)
    elif up or down:
        sign = 1.0 if up else -1.0
        Fq = (residual_at(sign * h) - r0) / (sign * h)
    else:
        raise InputError(f"{q} = {parameter_value(scene, q)}: no room for a difference")
    dxdq = -np.linalg.solve(J, Fq)
    if not coordinate and q in LOG_SCALED:
        dxdq = dxdq / parameter_value(scene, q)        # d/dq = (1/q) d/d ln q
    return dxdq


# --- through the results store -----------------------------------------------------------------------------------------
def stored(store: Store | None, what: str, scene: Scene, **arguments):
    """The result of `what` ("marginal", "limit_curves", "codim2_curve", "turn_curve", or "design" of
    `reproduction.boundaries.design`) for the scene and these keyword arguments, from the results store (computed and kept if
    missing): keyed on the scene's geometry, material, loading, stability and numerics and the arguments, so that
    a figure, the claims and the archive read one computation."""
    from reproduction.boundaries import design

    functions = {"marginal": marginal, "limit_curves": limit_curves, "codim2_curve": codim2_curve,
                 "turn_curve": turn_curve, "design": design.design}
    if what not in functions:
        raise InputError(f"unknown traced result {what!r}: expected one of {', '.join(functions)}")
    parts = {"what": what, **scene.part("geometry", "material", "loading", "stability", "numerics"),
             "arguments": arguments}
    return (store or Store(None)).memo("trace", parts, lambda: functions[what](scene, **arguments),
                                       f"{what}-{label_of(scene)}")
