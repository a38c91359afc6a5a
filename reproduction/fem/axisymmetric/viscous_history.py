"""The viscoelastic axisymmetric balloon along a load history (docs/viscoelastic.md, "Finite elements").

The same history as the radial solution (`reproduction.physics.history`): the controlled load (P̄ under control
"P", V̄ under "V") piecewise linear in time, the other load held at its scene value, from the state with C_v = I at
the equilibrium of the first load.

* Step (backward Euler, t -> t + h): the displacement solves R(u; C_v(u)) = 0 with each branch's state the
  local update `viscous.relax` from the state at t; Newton's tangent is the model's with each branch's share
  scaled by 1/(1 + h/tau_k) (the update's tangent at small strain), so the iteration converges linearly at a rate
  that does not depend on h.  A step that moves lambda_i by more than `max_dlambda` is refused (Newton jumped).
* Error control as the radial history: each step once with h and twice with h/2, the local error the larger of
  the lambda_i difference (relative) and the C_v^-1 difference over 2 (about that of ln xi), against `tol`;
  Richardson extrapolation of the state (L-stable), the displacement then solved again with the state frozen (the
  balance).  The step lands on every corner of the history.
* Events: with `modes`, the first sign change of each watched mode's eigenvalue of the instantaneous tangent (the
  state frozen: `eigen.EigenSolver`, the Legendre mode of each eigenvector), located in time by the Illinois method
  on states interpolated in C_v^-1 and solved with it frozen.  Where no step finds an equilibrium down to
  `min_step`: a snap-through (the instantaneous equilibrium ceased to exist), or, if the eigenvalue that fell most
  (relative to its first value, below 5%) is of a mode m >= 1, that mode's bifurcation at the last state and
  "no equilibrium" (`_end`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.axisymmetric.eigen import EigenSolver
from reproduction.fem.axisymmetric.model import ModelOptions
from reproduction.fem.axisymmetric.problem import BalloonProblem, ramp
from reproduction.fem.axisymmetric.viscous import ViscousBalloonModel
from reproduction.fem.newton import NewtonSolver
from reproduction.physics.history import HistoryEvent, LoadHistory
from reproduction.physics.viscous import Viscoelastic
from reproduction.progress import Progress
from reproduction.scene import Geometry, Loading, Material

__all__ = ["FemHistoryResult", "FemStepper", "integrate"]


class _NoEquilibrium(Exception):
    """A step found no equilibrium."""


@dataclass
class _State:
    t: float
    w: np.ndarray
    q: list
    lam: float
    dissipated: float = 0.0  # in the step that reached this state


@dataclass
class FemHistoryResult:
    """The time series over the accepted steps, the events, and the costs; `eigenvalues` {m: values} of the
    watched modes' eigenvalue of the instantaneous tangent at each step (NaN where SLEPc did not find the mode)."""

    t: np.ndarray
    lambda_i: np.ndarray
    lambda_o: np.ndarray
    P: np.ndarray
    V: np.ndarray
    dissipated: np.ndarray
    eigenvalues: dict = field(default_factory=dict)
    events: list = field(default_factory=list)
    steps: int = 0
    rejected: int = 0
    dofs: int = 0
    seconds: float = 0.0
    newton_iterations: int = 0

    def table(self) -> dict:
        """Columns for a CSV: t, lambda_i, lambda_o, P, V, dissipated, eigenvalue_m of each watched mode."""
        out = {"t": self.t, "lambda_i": self.lambda_i, "lambda_o": self.lambda_o, "P": self.P, "V": self.V,
               "dissipated": self.dissipated}
        out.update({f"eigenvalue_{m}": np.asarray(v) for m, v in self.eigenvalues.items()})
        return out


class FemStepper:
    """The model, its Newton solver and the loads of the history; `advance` is one backward-Euler step."""

    def __init__(self, geometry: Geometry, material: Material, viscoelastic: Viscoelastic, loading: Loading,
                 history: LoadHistory, options: ModelOptions, max_dlambda: float = 0.02, comm=MPI.COMM_WORLD):
        if loading.control not in ("P", "V"):
            raise InputError(f"the finite-element history steps control 'P' or 'V', not {loading.control!r} "
                             "(the radial history takes the other controls)")
        if loading.control == "V" and not geometry.has_de_layer:
            raise InputError("control 'V' needs a DE layer")
        self.loading, self.history, self.max_dlambda = loading, history, max_dlambda
        self.stepped = loading.control
        self.held = "V" if self.stepped == "P" else "P"
        self.held_value = float(loading.V if self.held == "V" else loading.P)
        self.model = ViscousBalloonModel(geometry, material, viscoelastic, options, comm)
        self.newton = NewtonSolver(self.model)
        self.iterations = 0

    def loads(self, t: float) -> dict:
        return {self.stepped: float(self.history.value(t)), self.held: self.held_value}

    def start(self) -> _State:
        """C_v = I, the held load then the first load of the history brought on by natural continuation."""
        m = self.model
        problem = BalloonProblem(m, self.held, self.newton, track=0)
        t0 = float(self.history.times[0])
        if self.held_value != 0.0:
            ramp(problem, self.held, self.held_value)
        first = self.loads(t0)[self.stepped]
        if first != 0.0:
            ramp(problem, self.stepped, first)
        m.set_loads(**self.loads(t0))
        self.newton.solve()
        return _State(t0, m.get_state(), m.viscous_state(), m.mean_inner_stretch())

    def advance(self, state: _State, h: float, guess: np.ndarray | None = None, atol: float = 1e-9,
                iterations: int = 60) -> _State:
        """The state at t + h: R(u; relax(state.q, u, h)) = 0 by Newton with the scaled tangent (refactorised
        when an iteration lowers the residual by less than 4)."""
        m, newton = self.model, self.newton
        m.set_state(state.w if guess is None else guess)
        m.set_loads(**self.loads(state.t + h))
        m.set_algorithmic(h)
        last = math.inf
        try:
            for it in range(iterations + 1):
                q = m.relax(state.q, h)
                norm = newton.residual().norm()
                if not math.isfinite(norm) or norm > 1e8:
                    raise _NoEquilibrium("the residual is not finite or diverged")
                if norm <= atol:
                    break
                if it == iterations:
                    raise _NoEquilibrium(f"no convergence in {iterations} iterations")
                if it == 0 or norm > 0.25 * last:
                    newton.tangent()
                newton.ksp.solve(newton.b, newton.dw)
                if newton.ksp.getConvergedReason() < 0:
                    raise _NoEquilibrium("MUMPS failed")
                newton.x.axpy(-1.0, newton.dw)
                newton.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
                self.iterations += 1
                last = norm
        finally:
            m.set_algorithmic(None)
        lam = m.mean_inner_stretch()
        if not abs(lam - state.lam) <= self.max_dlambda * state.lam:
            raise _NoEquilibrium("lambda_i jumped")
        m.remove_translation()
        return _State(state.t + h, m.get_state(), q, lam, m.dissipated())

    def frozen(self, t: float, w: np.ndarray, q: list) -> tuple[np.ndarray, float]:
        """The equilibrium at the loads of t with the state q frozen (Newton from w): (w, lambda_i)."""
        m = self.model
        m.set_state(w)
        m.set_viscous_state(q)
        m.set_loads(**self.loads(t))
        try:
            self.newton.solve()
        except ConvergenceError as why:
            raise _NoEquilibrium(str(why)) from None
        return m.get_state(), m.mean_inner_stretch()

    def observe(self, state: _State) -> tuple[float, float, float]:
        """(lambda_o, P̄, V̄) of a state (the mean outer stretch)."""
        m = self.model
        m.set_state(state.w)
        lo, hi = m.outer_radii()
        loads = self.loads(state.t)
        return 0.5 * (lo + hi) / m.geometry.R_o, loads["P"], loads["V"]


def _extrapolated(full: list, two: list) -> list:
    """2 two - full for each branch, each point's C_v^-1 rescaled to det = 1 (the isochoric flow)."""
    out = []
    for a, b in zip(full, two):
        c = 2.0 * b - a
        det = (c[:, 0] * c[:, 2] - c[:, 1] ** 2) * c[:, 3]
        out.append(c * np.where(det > 0.0, det, 1.0)[:, None] ** (-1.0 / 3.0))
    return out


def _error(full: _State, two: _State) -> float:
    lam = abs(two.lam - full.lam) / max(1.0, abs(two.lam))
    q = max((float(np.max(np.abs(a - b), initial=0.0)) for a, b in zip(full.q, two.q)), default=0.0)
    return max(lam, 0.5 * q)


class _EigenWatch:
    """The eigenvalue of each watched mode of the instantaneous tangent; the first sign change of each located."""

    def __init__(self, stepper: FemStepper, modes, nev: int):
        self.stepper, self.modes = stepper, [int(m) for m in modes]
        self.solver = EigenSolver(stepper.model, nev=max(nev, len(self.modes) + 2)) if self.modes else None
        self.found: set = set()
        self.history: dict = {m: [] for m in self.modes}
        self.last: dict = {}

    def values(self, state: _State) -> dict:
        if self.solver is None:
            return {}
        m = self.stepper.model
        m.set_state(state.w)
        m.set_viscous_state(state.q)
        m.set_loads(**self.stepper.loads(state.t))
        by_mode = self.solver.solve().by_mode()
        return {k: float(by_mode.get(k, math.nan)) for k in self.modes}

    def update(self, old: _State, new: _State) -> list:
        values = self.values(new)
        for k in self.modes:
            self.history[k].append(values.get(k, math.nan))
        events = []
        for k, value in values.items():
            before = self.last.get(k)
            if k in self.found or before is None or not (math.isfinite(before) and math.isfinite(value)):
                continue
            if before > 0.0 >= value:
                events.append(self._locate(k, old, new, before, value))
                self.found.add(k)
        self.last = {k: v for k, v in values.items() if math.isfinite(v)} | {
            k: v for k, v in self.last.items() if not math.isfinite(values.get(k, math.nan))}
        return sorted(events, key=lambda e: e.t)

    def start(self, state: _State) -> None:
        self.last = {k: v for k, v in self.values(state).items() if math.isfinite(v)}
        for k in self.modes:
            self.history[k].append(self.last.get(k, math.nan))

    def _locate(self, k: int, old: _State, new: _State, f0: float, f1: float, rtol: float = 1e-6) -> HistoryEvent:
        """The time of the zero of mode k's eigenvalue between two steps, by the Illinois method; the state at a
        time between them interpolated linearly in C_v^-1 and solved with it frozen."""
        s = self.stepper

        def at(t):
            a = (t - old.t) / (new.t - old.t)
            q = [(1 - a) * x + a * y for x, y in zip(old.q, new.q)]
            w, lam = s.frozen(t, (1 - a) * old.w + a * new.w, q)
            return _State(t, w, q, lam)

        a_t, b_t, fa, fb, side = old.t, new.t, f0, f1, 0
        t, state = b_t, new
        for _ in range(40):
            t = (a_t * fb - b_t * fa) / (fb - fa)
            try:
                state = at(t)
            except _NoEquilibrium:
                break
            ft = self.values(state).get(k, math.nan)
            if not math.isfinite(ft):
                break
            if ft > 0.0:
                a_t, fa = t, ft
                fb, side = (0.5 * fb, 1) if side == 1 else (fb, 1)
            else:
                b_t, fb = t, ft
                fa, side = (0.5 * fa, -1) if side == -1 else (fa, -1)
            if b_t - a_t < rtol * (new.t - old.t) or abs(ft) < 1e-12:
                break
        P, V = s.loads(t)["P"], s.loads(t)["V"]
        kind = "limit point" if k == 0 else "bifurcation"
        return HistoryEvent(kind, t, state.lam, P, V, m=k, note="eigenvalue of the instantaneous tangent crosses zero")


def integrate(geometry: Geometry, material: Material, viscoelastic: Viscoelastic, loading: Loading,
              history: LoadHistory, tol: float = 1e-4, mesh="coarse", kappa: float = 1e3, modes=(), nev: int = 6,
              first_step: float | None = None, min_step: float | None = None, fixed_step: float | None = None,
              max_steps: int = 100000, max_dlambda: float = 0.02, progress: bool = False) -> FemHistoryResult:
    """Follow `history` with the axisymmetric FE model (the module docstring).

    tol: the local tolerance (lambda_i relative, C_v^-1 / 2 absolute); mesh, kappa: the model's (`ModelOptions`);
    modes: Legendre modes m whose eigenvalue of the instantaneous tangent is watched (m = 0: the limit point);
    fixed_step: a constant step (no error control; convergence studies).  The history ends at a snap-through event,
    never with an exception for a load the balloon cannot hold."""
    if not isinstance(tol, (int, float)) or not 0.0 < tol < 0.1:
        raise InputError(f"tolerance tol = {tol!r} must be a number in (0, 0.1)")
    begin = time.perf_counter()
    electric = geometry.has_de_layer and (loading.control == "V" or loading.V != 0.0)
    options = ModelOptions(kappa=kappa, mesh=mesh, electric=electric)
    s = FemStepper(geometry, material, viscoelastic, loading, history, options, max_dlambda)
    t_end = float(history.times[-1])
    taus = viscoelastic.taus
    min_step = min_step or 1e-8 * max(history.span, float(taus.min(initial=1.0)))
    h = fixed_step or first_step or min(history.span / 20.0, 0.1 * float(taus.min(initial=history.span)))
    state = s.start()
    watch = _EigenWatch(s, modes, nev)
    watch.start(state)
    rows, events, dissipated = [], [], 0.0

    def record(st: _State):
        rows.append((st.t, st.lam, *s.observe(st), dissipated))

    record(state)
    steps, rejected, previous = 0, 0, None
    breaks = history.times[1:]
    bar = Progress(None, "FE history") if progress else None
    while state.t < t_end and steps < max_steps:
        upcoming = breaks[breaks > state.t + 1e-12 * max(1.0, abs(state.t))]
        landing = bool(upcoming.size) and h >= float(upcoming[0]) - state.t
        h = float(upcoming[0]) - state.t if landing else h
        guess = None if previous is None else state.w + (state.w - previous.w) * h / (state.t - previous.t)
        half_guess = None if guess is None else 0.5 * (state.w + guess)
        try:
            full = s.advance(state, h, guess)
            half = s.advance(state, 0.5 * h, half_guess)
            two = s.advance(half, 0.5 * h, full.w)
        except _NoEquilibrium as why:
            rejected += 1
            if h > min_step:
                h *= 0.25
                continue
            events.extend(_end(s, state, str(why), watch))
            break
        err = 1.0 if fixed_step else _error(full, two) / tol
        if err > 1.0 and not fixed_step:
            rejected += 1
            h *= max(0.2, 0.9 / math.sqrt(err))
            if h > min_step:
                continue
        q = _extrapolated(full.q, two.q)
        try:
            w, lam = s.frozen(two.t, 2.0 * two.w - full.w, q)
        except _NoEquilibrium:
            w, lam, q = two.w, two.lam, two.q
        t_new = float(upcoming[0]) if landing else two.t
        dissipated += half.dissipated + two.dissipated
        previous, state = state, _State(t_new, w, q, lam)
        steps += 1
        record(state)
        events.extend(watch.update(previous, state))
        if bar is not None and steps % 10 == 0:
            bar.step(f"t = {state.t:.4g} s  λ_i = {state.lam:.6f}  h = {h:.3g}")
        h = fixed_step or h * min(3.0, max(0.2, 0.9 / math.sqrt(max(err, 1e-12))))
    if bar is not None:
        bar.__exit__(None, None, None)
    if state.t < t_end and not any(e.kind in ("snap-through", "no equilibrium") for e in events):
        _, P, V = s.observe(state)
        events.append(HistoryEvent("stopped", state.t, state.lam, P, V, note=f"max_steps = {max_steps} reached"))
    cols = [np.array(c, dtype=float) for c in zip(*rows)]
    return FemHistoryResult(*cols, eigenvalues={k: np.array(v) for k, v in watch.history.items()}, events=events,
                            steps=steps, rejected=rejected, dofs=s.model.n_dofs,
                            seconds=time.perf_counter() - begin, newton_iterations=s.iterations)


def _end(s: FemStepper, state: _State, why: str, watch: _EigenWatch) -> list:
    """The events where no step finds an equilibrium: a snap-through (the instantaneous equilibrium ceased to exist:
    of the watched modes m = 0's eigenvalue fell most, or none is watched), or, where a mode m >= 1's eigenvalue fell
    most (below 5% of its first value), the bifurcation of that mode at the last state and the end of the path."""
    _, P, V = s.observe(state)
    ratios = {}
    for m, values in watch.history.items():
        finite = np.asarray(values)[np.isfinite(values)]
        if finite.size >= 2 and finite[0] > 0.0:
            ratios[m] = finite[-1] / finite[0]
    m = min(ratios, key=ratios.get) if ratios else 0
    if m == 0 or ratios[m] >= 0.05:
        return [HistoryEvent("snap-through", state.t, state.lam, P, V,
                      note=f"no step finds an equilibrium ({why}): the instantaneous equilibrium ceased to exist")]
    note = f"the eigenvalue of mode {m} of the instantaneous tangent fell to {ratios[m]:.2g} of its first value"
    out = [] if m in watch.found else [HistoryEvent("bifurcation", state.t, state.lam, P, V, m=m,
                                             note=f"{note}; no step finds an equilibrium beyond")]
    return out + [HistoryEvent("no equilibrium", state.t, state.lam, P, V, note=f"{why}; {note}")]
