"""Time integration of the viscoelastic radial problem under a load history (docs/viscoelastic.md).

The unknowns are the inner stretch λ_i(t) (algebraic: the radial balance, `viscous.loads_residual` = 0) and the
viscous state s = ln ξ at the wall's Gauss nodes (eq. V-evolution).  One step is backward Euler: for a trial λ_i
each node's s solves s' = s + h ṡ(λ, s') by a bracketed Newton (pointwise, vectorised), and λ_i solves the
balance by Newton.  The step is doubled for a local error estimate (one step h against two of h/2), the two
are combined by Richardson extrapolation (|R(z)| <= 1 for Re z <= 0 and R -> 0 as z -> -∞: L-stable), λ_i is
projected back on the balance, and h adapts to `tol` (a local tolerance on λ_i and s; the global error is of the
same order, the convergence table in docs/viscoelastic.md).

Events: "snap-through" (the instantaneous equilibrium ceases to exist: the step shrinks below `min_step` at a
fold of the balance in λ_i with s frozen), "breakdown" (Ē = Q̄/r_i^2 reaches Ē_B0 λ_i^k, `breakdown.py`),
"locking" (a prescribed volume beyond the Gent limit), and "bifurcation" (the first root of each mode's
bifurcation function of the instantaneous state, `impedance.bifurcation_terms` with the frozen viscous field).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from reproduction.errors import InputError
from reproduction.physics import impedance, radial, viscous
from reproduction.progress import Progress
from reproduction.scene import MECHANICAL_CONTROLS, Geometry, Loading, Material

#: The events that end a history.
ENDINGS = ("snap-through", "breakdown", "locking", "no equilibrium")

__all__ = ["LoadHistory", "load_history", "HistoryEvent", "HistoryResult", "integrate", "Stepper",
           "instantaneous_states", "bifurcation_watch", "ENDINGS"]


@dataclass(frozen=True)
class LoadHistory:
    """A piecewise-linear load: values at strictly increasing times (seconds)."""

    times: np.ndarray
    values: np.ndarray

    def value(self, t):
        return np.interp(t, self.times, self.values)

    @property
    def span(self) -> float:
        return float(self.times[-1] - self.times[0])


def load_history(points) -> LoadHistory:
    """[[t0, v0], [t1, v1], ...] -> LoadHistory (InputError unless >= 2 finite points, times increasing)."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"history = {points!r} must be a list of [t, value] pairs of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 2:
        raise InputError(f"history must be at least two [t, value] pairs, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError("history holds a NaN or an infinite number: every time and value must be finite")
    if np.any(np.diff(arr[:, 0]) <= 0.0):
        raise InputError(f"history times {arr[:, 0].tolist()} must be strictly increasing")
    return LoadHistory(arr[:, 0].copy(), arr[:, 1].copy())


@dataclass(frozen=True)
class HistoryEvent:
    """Something met along a history: kind, time t (s), inner stretch, the loads, and the mode (bifurcations)."""

    kind: str
    t: float
    lambda_i: float
    P: float
    V: float
    m: int | None = None
    note: str = ""

    def to_dict(self) -> dict:
        out = {"kind": self.kind, "t": self.t, "lambda_i": self.lambda_i, "P": self.P, "V": self.V}
        if self.m is not None:
            out["m"] = self.m
        if self.note:
            out["note"] = self.note
        return out


@dataclass
class HistoryResult:
    """The time series (arrays over the accepted steps) and the events; xi_inner, xi_outer (steps, K): ξ of each
    branch slot at the innermost and outermost node of its layer; dissipated in units of (4π/3) μ^d R_o^3."""

    t: np.ndarray
    lambda_i: np.ndarray
    lambda_o: np.ndarray
    P: np.ndarray
    V: np.ndarray
    Q: np.ndarray
    xi_inner: np.ndarray
    xi_outer: np.ndarray
    dissipated: np.ndarray
    events: list = field(default_factory=list)
    steps: int = 0
    rejected: int = 0
    s_final: np.ndarray | None = None

    def table(self) -> dict:
        """Columns for a CSV: t, lambda_i, lambda_o, P, V, Q, xi_inner_k, xi_outer_k, dissipated."""
        out = {"t": self.t, "lambda_i": self.lambda_i, "lambda_o": self.lambda_o, "P": self.P, "V": self.V,
               "Q": self.Q}
        for k in range(self.xi_inner.shape[1]):
            out[f"xi_inner_{k}"] = self.xi_inner[:, k]
            out[f"xi_outer_{k}"] = self.xi_outer[:, k]
        out["dissipated"] = self.dissipated
        return out


class _NoEquilibrium(Exception):
    """A step found no equilibrium (past a fold, or Newton did not converge)."""


class Stepper:
    """The discrete problem: loads at a time, the backward-Euler step, the balance with s frozen."""

    def __init__(self, geometry: Geometry, material: Material, model: viscous.Viscoelastic, loading: Loading,
                 history: LoadHistory, n: int = 16):
        if loading.control == "volume" or loading.mechanical == "volume":
            self.mechanical = "volume"
        else:
            self.mechanical = loading.mechanical
        self.electrical = loading.electrical if geometry.has_de_layer else "V"
        self.loading, self.history = loading, history
        self.grid = viscous.wall_grid(geometry, material, model, n)
        self.window = radial.lambda_window(geometry, material, loading.lambda_range)
        self.controlled_mechanical = loading.control in MECHANICAL_CONTROLS
        self.t_now = float(history.times[0])

    def loads(self, t):
        """(mechanical value, electrical value X) at time t."""
        c = float(self.history.value(t))
        if self.controlled_mechanical:
            return c, float(self.loading.fixed)
        return float(self.loading.fixed), c

    def residual(self, lam_i, s, t):
        m, X = self.loads(t)
        return float(viscous.loads_residual(lam_i, s, self.mechanical, m, X, self.grid, self.electrical,
                                            self.loading.reservoir))

    def relax(self, lam_i, s_old, h):
        """s' = s + h ṡ(λ, s') at every node (eq. V-evolution by backward Euler): bracketed Newton, s' between
        s and ln λ (the branch relaxes towards λ_e = 1)."""
        lam = viscous.node_values(lam_i, self.grid)
        target = np.broadcast_to(np.log(lam), s_old.shape)
        lo, hi = np.minimum(s_old, target), np.maximum(s_old, target)
        s = s_old.copy()
        for _ in range(60):
            g = s - s_old - h * viscous.evolution_rate(lam, s, self.grid)
            lam_e = viscous.branch_stretch(lam, s)
            dg = 1.0 + h * lam_e * viscous.rate_slope(lam, s, self.grid)
            # g is increasing in s: keep the bracket and step by Newton inside it
            lo, hi = np.where(g < 0.0, s, lo), np.where(g > 0.0, s, hi)
            trial = s - g / dg
            trial = np.where((trial >= lo) & (trial <= hi), trial, 0.5 * (lo + hi))
            change = np.max(np.abs(trial - s), initial=0.0)
            s = trial
            if change < 1e-14:
                break
        return s

    def balance(self, lam_i, s_of, t, guess=None, iterations: int = 40):
        """λ_i with residual(λ_i, s_of(λ_i), t) = 0 by Newton from `guess` (or lam_i), the slope by a finite
        difference and then by secant updates; raises _NoEquilibrium past a fold (slope of the wrong sign), off the
        window, or without convergence.  lam_i: the last state (the root must be connected to it)."""
        if self.mechanical == "volume":
            lam = float(np.cbrt(self.loads(t)[0]) / self.grid.geometry.R_i)
            if not self.window[0] < lam < self.window[1]:
                raise _NoEquilibrium("locking")
            return lam, s_of(lam)
        lo, hi = self.window
        lam = float(guess if guess is not None and lo < guess < hi else lam_i)
        F, slope = self.residual(lam, s_of(lam), t), None
        for _ in range(iterations):
            if slope is None:
                d = 1e-7 * lam
                slope = (self.residual(lam + d, s_of(lam + d), t) - F) / d
            if not slope > 0.0:
                raise _NoEquilibrium("fold")
            new = lam - F / slope
            if not lo < new < hi:
                new = min(max(new, lam - 0.5 * (lam - lo)), lam + 0.5 * (hi - lam))
            if abs(new - lam) < 1e-13 * lam:
                self._connected(lam_i, new, s_of, t)
                return new, s_of(new)
            F_new = self.residual(new, s_of(new), t)
            secant = (F_new - F) / (new - lam)
            # a secant of the wrong sign or far from the last slope: take a fresh finite difference
            slope = secant if secant > 0.0 and 0.2 * slope < secant < 5.0 * slope else None
            lam, F = new, F_new
        raise _NoEquilibrium("newton")

    def _connected(self, start, root, s_of, t, points: int = 3):
        """Raise _NoEquilibrium if the balance is not increasing all the way from `start` to `root`: Newton jumped
        over a fold to another branch."""
        if abs(root - start) < 2e-2 * start:
            return
        for lam in np.linspace(start, root, points + 2)[1:-1]:
            d = 1e-7 * lam
            if not self.residual(lam + d, s_of(lam + d), t) > self.residual(lam, s_of(lam), t):
                raise _NoEquilibrium("fold")

    def step(self, lam_i, s, t, h, guess=None):
        """One backward-Euler step from (λ_i, s) at t to t + h (Newton from `guess`)."""
        return self.balance(lam_i, lambda lam: self.relax(lam, s, h), t + h, guess)

    def frozen(self, lam_i, s, t, guess=None):
        """The balance with the viscous state frozen (the instantaneous equilibrium)."""
        return self.balance(lam_i, lambda lam: s, t, guess)[0]

    def fold(self, lam_i, s, t):
        """The fold of the instantaneous balance at or just beyond λ_i (s frozen): the first λ from 0.98 λ_i up
        where ∂residual/∂λ_i turns from positive to negative, or None."""
        slope = lambda lam: (self.residual(lam * (1 + 1e-7), s, t) - self.residual(lam * (1 - 1e-7), s, t)) / (
            2e-7 * lam)
        lo, hi = self.window
        grid = np.geomspace(max(lo * (1 + 1e-6), 0.98 * lam_i), hi * (1 - 1e-6), 600)
        values = np.array([slope(x) for x in grid])
        turn = np.nonzero((values[:-1] > 0.0) & (values[1:] <= 0.0))[0]
        if not turn.size:
            return None
        k = int(turn[0])
        return float(brentq(slope, grid[k], grid[k + 1], xtol=1e-12))

    def state(self, lam_i, s, t):
        """(λ_o, P̄, V̄, Q̄) of a state."""
        g = self.grid.geometry
        m, X = self.loads(t)
        P = float(viscous.state_pressure(lam_i, X, s, self.grid, self.electrical))
        V, Q = 0.0, 0.0
        if g.has_de_layer:
            q = float(radial.charge_per_voltage(lam_i, g))
            V, Q = (X, X * q) if self.electrical == "V" else (X / q, X)
        return float(radial.interface_stretches(lam_i, g)[1]), P, V, Q


def _face_indices(grid: viscous.WallGrid):
    """For each slot, the indices of the innermost and outermost node of its layer."""
    inner, outer = [], []
    for k in range(grid.shape[0]):
        nodes = np.nonzero(grid.active[k])[0]
        nodes = nodes if nodes.size else np.array([0])
        inner.append(nodes[0])
        outer.append(nodes[-1])
    return np.array(inner, int), np.array(outer, int)


def _breakdown_margin(lam_i, Q, loading: Loading, geometry: Geometry):
    return Q / (lam_i * geometry.R_i) ** 2 / lam_i**loading.breakdown_exponent


def integrate(geometry: Geometry, material: Material, model: viscous.Viscoelastic, loading: Loading,
              history: LoadHistory, tol: float = 1e-6, n: int = 16, first_step: float | None = None,
              min_step: float | None = None, max_steps: int = 200000, progress: bool = False,
              bifurcation=None, fixed_step: float | None = None) -> HistoryResult:
    """Integrate the radial problem along `history` (the controlled load of `loading`; the other load held at its
    value), from the relaxed state (ξ = 1) at the equilibrium of the first load.

    tol: local tolerance on λ_i (relative) and s = ln ξ (absolute); n: Gauss points per layer; fixed_step: a
    constant step (no adaptation; for convergence studies); bifurcation: None or a callable
    (λ_i, s, t, stepper) -> {m: value} whose sign change marks a bifurcation of mode m (`bifurcation_watch`).
    Returns a HistoryResult; the path ends at a snap-through, breakdown or locking event (never an exception for a
    load the balloon cannot hold)."""
    if not (isinstance(tol, float) or isinstance(tol, int)) or not (0.0 < tol < 0.1) or math.isnan(tol):
        raise InputError(f"tolerance tol = {tol!r} must be a number in (0, 0.1)")
    stepper = Stepper(geometry, material, model, loading, history, n)
    t0, t_end = float(history.times[0]), float(history.times[-1])
    min_step = min_step if min_step is not None else 1e-10 * max(history.span, float(model.taus.min(initial=1.0)))
    h = fixed_step or first_step or min(history.span / 20.0, 0.1 * float(model.taus.min(initial=history.span)))
    s = np.zeros(stepper.grid.shape)
    start = _start(stepper, t0)
    if start is None:
        raise InputError(f"no equilibrium carries the first load of the history ({history.values[0]}) at t = {t0}")
    lam = start
    inner, outer = _face_indices(stepper.grid)
    rows, events = [], []
    dissipated = 0.0
    rate = viscous.dissipation_rate(lam, s, stepper.grid)

    def record(t, lam, s):
        lam_o, P, V, Q = stepper.state(lam, s, t)
        xi = np.exp(s)
        rows.append((t, lam, lam_o, P, V, Q, xi[np.arange(xi.shape[0]), inner], xi[np.arange(xi.shape[0]), outer],
                     dissipated))

    record(t0, lam, s)
    t, steps, rejected = t0, 0, 0
    lam_prev, h_prev = lam, 1.0
    watch = _Watch(stepper, loading, bifurcation, lam, s, t0)
    bar = Progress(None, "history") if progress else None
    breaks = history.times[1:]
    while t < t_end and steps < max_steps:
        upcoming = breaks[breaks > t + 1e-12 * max(1.0, abs(t))]
        landing = bool(upcoming.size) and h >= float(upcoming[0]) - t
        h = float(upcoming[0]) - t if landing else h
        speed = (lam - lam_prev) / h_prev
        try:
            full = stepper.step(lam, s, t, h, lam + speed * h)
            half = stepper.step(lam, s, t, 0.5 * h, lam + speed * 0.5 * h)
            two = stepper.step(half[0], half[1], t + 0.5 * h, 0.5 * h, half[0] + speed * 0.5 * h)
        except _NoEquilibrium as why:
            rejected += 1
            if h > min_step:
                h *= 0.25
                continue
            events.append(_end_event(stepper, str(why), lam, s, t))
            break
        err = max(abs(two[0] - full[0]) / max(1.0, abs(two[0])), float(np.max(np.abs(two[1] - full[1]),
                                                                             initial=0.0))) / tol
        if fixed_step:
            err = 1.0
        elif err > 1.0:
            rejected += 1
            h *= max(0.2, 0.9 / math.sqrt(err))
            if h > min_step:
                continue
        s_new = 2.0 * two[1] - full[1]
        try:
            lam_new = stepper.frozen(two[0], s_new, t + h, two[0])
        except _NoEquilibrium:
            s_new, lam_new = two[1], two[0]
        rate_new = viscous.dissipation_rate(lam_new, s_new, stepper.grid)
        dissipated += 0.5 * h * (rate + rate_new)
        t_old, lam_old, s_old = t, lam, s
        lam_prev, h_prev = lam, h
        t, lam, s, rate = (float(upcoming[0]) if landing else t + h), lam_new, s_new, rate_new
        steps += 1
        record(t, lam, s)
        found = watch.update(t_old, lam_old, s_old, t, lam, s)
        events.extend(found)
        if bar is not None and steps % 50 == 0:
            bar.step(f"t = {t:.4g} s  λ_i = {lam:.6f}  h = {h:.3g}")
        if any(e.kind in ("breakdown",) for e in found):
            break
        h = fixed_step if fixed_step else h * min(3.0, max(0.2, 0.9 / math.sqrt(max(err, 1e-12))))
    if bar is not None:
        bar.__exit__(None, None, None)
    if t < t_end and not any(e.kind in ENDINGS for e in events):
        _, P, V, _ = stepper.state(lam, s, t)
        events.append(HistoryEvent("stopped", t, lam, P, V, note=f"max_steps = {max_steps} reached before t = {t_end}"))
    cols = list(zip(*rows))
    arrays = [np.array(c, dtype=float) for c in cols]
    return HistoryResult(*arrays[:6], np.array(cols[6]), np.array(cols[7]), arrays[8], events, steps, rejected,
                         s_final=s)


def _start(stepper: Stepper, t0: float):
    """The relaxed equilibrium at the first load (s = 0): the smallest root on the window (the loading branch)."""
    s0 = np.zeros(stepper.grid.shape)
    if stepper.mechanical == "volume":
        try:
            return stepper.frozen(1.0, s0, t0)
        except _NoEquilibrium:
            return None
    lo, hi = stepper.window
    grid = np.geomspace(lo, hi, 2000)[1:-1]
    values = np.array([stepper.residual(x, s0, t0) for x in grid])
    cross = np.nonzero((values[:-1] < 0.0) & (values[1:] >= 0.0))[0]
    if cross.size == 0:
        return None
    # the root nearest the unloaded stretch 1 on the increasing part
    k = int(cross[np.argmin(np.abs(np.log(grid[cross])))])
    return float(brentq(lambda x: stepper.residual(x, s0, t0), grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15))


def _end_event(stepper: Stepper, why: str, lam, s, t) -> HistoryEvent:
    """The event that ends a history where no step finds an equilibrium."""
    _, P, V, _ = stepper.state(lam, s, t)
    if why == "locking":
        return HistoryEvent("locking", t, lam, P, V, note="the prescribed volume is beyond the Gent locking stretch")
    fold = stepper.fold(lam, s, t)
    if fold is None:
        return HistoryEvent("no equilibrium", t, lam, P, V, note="no step finds an equilibrium and no fold was found")
    _, P_f, V_f, _ = stepper.state(fold, s, t)
    return HistoryEvent("snap-through", t, fold, P_f, V_f,
                 note=f"fold of the instantaneous equilibrium; last state λ_i = {lam:.8g} at P̄ = {P:.8g}")


class _Watch:
    """The breakdown and bifurcation events between accepted steps, located in time by bisection on states
    interpolated in s and projected on the balance."""

    def __init__(self, stepper: Stepper, loading: Loading, bifurcation, lam, s, t):
        self.stepper, self.loading, self.bifurcation = stepper, loading, bifurcation
        self.found_modes: set = set()
        self.broken = False
        self.values = self._values(lam, s, t)

    def _values(self, lam, s, t) -> dict:
        out = {}
        g = self.stepper.grid.geometry
        if self.loading.breakdown is not None and g.has_de_layer:
            Q = self.stepper.state(lam, s, t)[3]
            out["breakdown"] = _breakdown_margin(lam, Q, self.loading, g) - self.loading.breakdown
        if self.bifurcation is not None:
            for m, value in self.bifurcation(lam, s, t, self.stepper).items():
                if m not in self.found_modes:
                    out[m] = value
        return out

    def update(self, t0, lam0, s0, t1, lam1, s1) -> list:
        new = self._values(lam1, s1, t1)
        events = []
        for key, value in new.items():
            old = self.values.get(key)
            if old is None or not np.isfinite(old) or not np.isfinite(value) or np.sign(old) == np.sign(value):
                continue
            if key == "breakdown" and (old > 0.0 or self.broken):
                continue
            t, lam, s = self._locate(key, t0, lam0, s0, t1, lam1, s1, old)
            _, P, V, _ = self.stepper.state(lam, s, t)
            if key == "breakdown":
                self.broken = True
                events.append(HistoryEvent("breakdown", t, lam, P, V))
            else:
                self.found_modes.add(key)
                events.append(HistoryEvent("bifurcation", t, lam, P, V, m=int(key)))
        self.values = new
        return sorted(events, key=lambda e: e.t)

    def _locate(self, key, t0, lam0, s0, t1, lam1, s1, value0, iterations: int = 40):
        def state(t):
            a = (t - t0) / (t1 - t0)
            s = (1 - a) * s0 + a * s1
            try:
                lam = self.stepper.frozen((1 - a) * lam0 + a * lam1, s, t)
            except _NoEquilibrium:
                lam = (1 - a) * lam0 + a * lam1
            return lam, s

        lo, hi = t0, t1
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            lam, s = state(mid)
            value = self._values_for(key, lam, s, mid)
            if np.sign(value) == np.sign(value0):
                lo = mid
            else:
                hi = mid
            if hi - lo < 1e-9 * (t1 - t0):
                break
        t = 0.5 * (lo + hi)
        return (t, *state(t))

    def _values_for(self, key, lam, s, t):
        if key == "breakdown":
            Q = self.stepper.state(lam, s, t)[3]
            return _breakdown_margin(lam, Q, self.loading, self.stepper.grid.geometry) - self.loading.breakdown
        return self.bifurcation(lam, s, t, self.stepper)[key]


# --- the instantaneous state for the impedance method ---------------------------------------------------------------
def instantaneous_states(lam_i: float, s, stepper: Stepper) -> impedance.WallStates:
    """The state (λ_i, s) as a batch of one for `impedance.bifurcation_terms`: its loads, and each layer's branches
    frozen, s_k(R) the Legendre interpolant of its values at the layer's Gauss nodes (eq. V-tangent)."""
    grid = stepper.grid
    g = grid.geometry
    _, P, V, Q = stepper.state(lam_i, s, stepper.t_now)
    x = radial.legendre_rule(grid.n)[0]
    inverse = np.linalg.inv(np.polynomial.legendre.legvander(x, grid.n - 1))
    branches = {}
    for layer, nodes, gent in (("de", grid.in_de, grid.material.Gd), ("elastic", ~grid.in_de, grid.material.Ge)):
        slots = np.nonzero(grid.active[:, nodes].any(axis=1))[0] if nodes.any() else np.array([], int)
        if slots.size:
            values = s[np.ix_(slots, np.nonzero(nodes)[0])]                  # (K, n) at the Gauss nodes
            mu = grid.mu[slots][:, nodes][:, 0]
            branches[layer] = impedance.FrozenBranches(mu, float(gent), (values @ inverse.T)[None])
    one = lambda v: np.array([float(v)])
    return impedance.WallStates(one(g.R_i), one(g.R_m), one(lam_i * g.R_i), one(Q if g.has_de_layer else 0.0),
                                one(P), grid.material, g.has_de_layer, g.has_elastic_layer, branches or None)


def bifurcation_watch(modes, electrical: str = "grounded-interface", steps_per_decay=impedance.STEPS_PER_DECAY):
    """A `bifurcation` callable for `integrate`: the sign times log-size of the bifurcation function of each mode
    m >= 1 on the instantaneous state (`impedance.bifurcation_terms`; its sign changes at a root)."""
    modes = [int(m) for m in modes]
    if any(m < 1 for m in modes):
        raise InputError(f"modes {modes}: the history watches the modes m >= 1 (m = 0 is the snap-through)")

    def values(lam_i, s, t, stepper):
        stepper.t_now = t
        states = instantaneous_states(lam_i, s, stepper)
        batch = impedance.concatenate([states] * len(modes))
        sign, _ = impedance.bifurcation_terms(batch, np.array(modes), electrical, steps_per_decay)
        return {m: float(v) for m, v in zip(modes, sign)}

    return values
