"""A finite-element path that steps the charge, the gas amount or the cavity volume (docs/incremental.md §10).

Under pressure or voltage control the continuation's parameter is a load of the model (`BalloonProblem`).  Under
the other controls the load the control frees becomes an unknown and one scalar equation joins the residual:

* charge (parameter Q̄, P̄ held): V̄ is free, G = q(w, V̄) - 4 pi (R_m - R_i) Q̄ with q = -dPi/dV̄ the electrode's
  charge (`fem.controls.charge_of`);
* gas (parameter n̄, the amount P̄ (v̄_cav + v̄_res), V̄ held): P̄ is free, G = P̄ (v_cav + v_res) - (4 pi/3) n̄
  (the true volumes of the model, the scene's in units of 4 pi R_o³ / 3; this form stays regular at n̄ = P̄ = 0);
* volume (parameter v̄, V̄ held): P̄ is free, G = v_cav - (4 pi/3) v̄.

The same bordered problem also *holds* a control and steps the other load (`holding`): a balloon of fixed charge
loaded by the pressure (Q̄ held, P̄ stepped), or a fixed amount of gas actuated by the voltage (n̄ held, V̄ stepped);
then G's parameter is the held value and p the stepped load, dF/dp = (dR/dp, 0) (neither row depends on it).

x = (w, s), s the freed load, held by rank 0 (under MPI the other ranks hold their owned entries of w only).  The
Jacobian [[K, b], [a^T, c]] (b = dR/ds: `fem.controls.border_column`; a = dG/dw; c = dG/ds) is solved by block
elimination with the factorisation of K the base problem makes (two solves), so the continuation engine needs
no change.  The metric weighs s zero: a step is the mean displacement and the parameter, as for the base
problem.  Each point records the freed load, the control's parameter and `n_unstable_<control>`, the unstable
directions under the control (`fem.controls.unstable_count`), beside `n_unstable` under pressure and voltage.
"""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

from reproduction.errors import InputError
from reproduction.fem.axisymmetric import controls
from reproduction.fem.axisymmetric.controls import VOLUME_UNIT
from reproduction.fem.axisymmetric.problem import natural_to, uncounted

#: control -> the name of its parameter (the load it frees: `controls.FREED`)
PARAMETER = {"Q": "Q", "gas": "gas_amount", "volume": "volume"}


class ControlledProblem:
    """F(x, p) = (R(w; loads), G(w, s; p)) for `control` in "Q", "gas", "volume" over a `BalloonProblem` `base`
    whose model holds the fixed load (module docstring); `reservoir`: v̄_res of gas control."""

    def __init__(self, base, control: str, reservoir: float = 0.0, step: str | None = None):
        """`step`: None to step the control's parameter, or the load ("P" under charge control, "V" under gas or
        volume control) to step with the control's parameter held at its value in the model's current state."""
        if control not in PARAMETER:
            raise InputError(f"control {control!r}: a controlled finite-element path steps one of "
                             f"{', '.join(PARAMETER)}")
        if control == "Q" and not base.model.has_potential:
            raise InputError("charge control needs the potential unknowns (a DE layer and a voltage)")
        self.control, self.reservoir = control, float(reservoir)
        self.freed, self.parameter = controls.FREED[control], PARAMETER[control]
        self.base = base.with_parameter(self.freed)
        self.model = self.base.model
        comm = self.model.comm
        self.root = comm.rank == 0
        self.charge_scale = 4 * math.pi * (self.model.geometry.R_m - self.model.geometry.R_i)
        self.step, self.stepper, self.held_value = None, None, None
        if step is not None:
            if step not in ("P", "V") or step == self.freed:
                raise InputError(f"holding the {control} control frees {self.freed}̄: the load to step is the other "
                                 f"one ({'V' if self.freed == 'P' else 'P'}), not {step!r}")
            self.stepper = base.with_parameter(step)
            self.held_value = self.p  # before `step` is set: the control's own value
            self.step = step

    # --- state ------------------------------------------------------------------------------------------------
    def split(self, x) -> tuple[np.ndarray, float]:
        """(w, s): the model's owned entries and the freed load (from rank 0)."""
        x = np.asarray(x, dtype=float)
        n = self.model.n_owned
        s = self.model.comm.bcast(float(x[n]) if self.root else None, root=0)
        return x[:n], s

    def join(self, w, s: float) -> np.ndarray:
        return np.append(w, s) if self.root else np.array(w, dtype=float)

    def state(self) -> np.ndarray:
        """The model's current state and freed load as x."""
        return self.join(self.model.get_state(), self.base.p)

    @property
    def stepped(self) -> str:
        """The name of p: the control's (Q, gas, volume) or, holding the control, the stepped load's."""
        return self.step or self.control

    @property
    def p(self) -> float:
        """The control's parameter at the model's current state (Q̄, n̄ or v̄); holding it, the stepped load."""
        m = self.model
        if self.step is not None:
            return float(m.loads[self.step])
        if self.control == "Q":
            return controls.charge_of(m) / self.charge_scale
        volume = m.cavity_volume()
        if self.control == "gas":
            return float(m.P.value) * (volume + VOLUME_UNIT * self.reservoir) / VOLUME_UNIT
        return volume / VOLUME_UNIT

    def load(self, x, p) -> None:
        w, s = self.split(x)
        self._at(p)
        self.base.load(w, s)

    def _at(self, p: float) -> None:
        """Holding the control: the stepped load p into the model."""
        if self.step is not None:
            self.model.set_loads(**{self.step: p})

    # --- the control's equation ---------------------------------------------------------------------------
    def _equation(self, p: float) -> float:
        """G at the model's current state for the parameter value p (holding the control: its held value)."""
        m = self.model
        p = p if self.step is None else self.held_value
        if self.control == "Q":
            return controls.charge_of(m) - self.charge_scale * p
        volume = m.cavity_volume()
        if self.control == "gas":
            return float(m.P.value) * (volume + VOLUME_UNIT * self.reservoir) - VOLUME_UNIT * p
        return volume - VOLUME_UNIT * p

    def row_scale(self) -> float:
        """G's derivatives in w are the Lagrangian's s-row (dPi/ds: -v_cav, or -q) times this: -1 (charge, volume)
        or -P̄ (gas, G = P̄ (v_cav + v_res) - n), at the model's current state."""
        return -float(self.model.P.value) if self.control == "gas" else -1.0

    def _border(self) -> tuple[np.ndarray, np.ndarray, float]:
        """(b = dR/ds, a = dG/dw, c = dG/ds) at the model's current state: b is the base problem's dF/dp in the
        freed load (-dv_cav/dw, or dR/dV̄), a = `row_scale` b (charge: dq/dw = -d²Pi/dV̄ dw)."""
        m = self.model
        b = self.base.dF_dp(self.base.state(), self.base.p)
        if self.control == "Q":
            c = -controls.capacitance_term(m)     # dq/dV̄ = -Pi_VV
        elif self.control == "gas":
            c = m.cavity_volume() + VOLUME_UNIT * self.reservoir
        else:
            c = 0.0
        return b, self.row_scale() * b, c

    # --- what the detection reads --------------------------------------------------------------------------
    @property
    def counts(self) -> dict:
        return self.base.counts

    @property
    def seconds(self) -> dict:
        return self.base.seconds

    def spectrum(self, x, p):
        """The eigenpairs of K at (w, s), P̄ and V̄ held.  Those of m >= 1 are also the control's: a control borders
        K along m = 0 only (the cavity volume and the electrode charge do not change to first order along P_m,
        m >= 1, docs/incremental.md §10); the m = 0 stability under the control is the count's."""
        w, s = self.split(x)
        self._at(p)
        return self.base.spectrum(w, s)

    # --- the continuation's interface ---------------------------------------------------------------------
    def residual(self, x, p):
        w, s = self.split(x)
        self._at(p)
        r = self.base.residual(w, s)
        return self.join(r, self._equation(p))

    def residual_norm(self, r) -> float:
        return math.sqrt(self.model.comm.allreduce(float(np.dot(r, r)), op=MPI.SUM))

    def dF_dp(self, x, p):
        w, s = self.split(x)
        if self.step is not None:  # dR/dp of the stepped load; G does not depend on it
            self.base.load(w, s)
            return self.join(self.stepper.dF_dp(w, p), 0.0)
        dG = -self.charge_scale if self.control == "Q" else -VOLUME_UNIT
        return self.join(np.zeros_like(w), dG)

    def jacobian(self, x, p):
        w, s = self.split(x)
        self._at(p)
        solve_K = self.base.jacobian(w, s)
        b, a, c = self._border()
        z_b = solve_K([b])[0]
        comm = self.model.comm
        dot = lambda u, v: comm.allreduce(float(np.dot(u, v)), op=MPI.SUM)
        schur = c - dot(a, z_b)

        def solve(vectors):
            out = []
            for r in vectors:
                r_w, r_s = self.split(r)
                z = solve_K([r_w])[0]
                y_s = (r_s - dot(a, z)) / schur
                out.append(self.join(z - z_b * y_s, y_s))
            return out

        return solve

    def inner(self, a, b) -> float:
        return self.base.inner(self.split(a)[0], self.split(b)[0])

    def observables(self, x, p) -> dict:
        w, s = self.split(x)
        self._at(p)
        if self.base.inertia and not self.base.holds:
            # n_unstable from the LDL^T inertia of the tangent the corrector left factorised (the count below
            # needs it too), not from a SLEPc solve: this problem steps without the base's eigenvalues
            out = uncounted(self.base, self.freed).observables(w, s)
            self.base.solver_at(w, s)
            out["n_unstable"] = self.base.unstable_from_factorisation()
        else:
            out = self.base.observables(w, s)
        out[self.parameter] = float(p if self.step is None else self.held_value)
        out[f"n_unstable_{self.control}"] = controls.unstable_count(self.base, w, s, (self.control,), self.reservoir)
        return out


def holding(base, control: str, value: float, step: str, reservoir: float = 0.0, quiet: bool = True):
    """The path that steps `step` (P̄ at a held charge, V̄ at a held gas amount or volume) from the model's state, the
    control's parameter first brought there to `value` (`problem.natural_to`; the other load held: at
    zero of the stepped one a charge-controlled path has no fold, nor a gas one without a reservoir)."""
    natural_to(ControlledProblem(base, control, reservoir), value, PARAMETER[control], quiet)
    return ControlledProblem(base, control, reservoir, step=step)
