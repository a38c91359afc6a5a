"""Newton's method for the balloon model, with one MUMPS factorisation object reused across iterations.

Two problems, both on the same matrix and KSP (MUMPS keeps its symbolic analysis):

* `solve()`: loads fixed (pressure and voltage control), R(w) = 0.
* `solve_bordered(parameter, constraint)`: one load is an unknown, fixed by one scalar equation c(w, p) = 0
  (cavity-volume control here, the arclength equation in a continuation).  The bordered system
      [K    R_p] [dw]     [R]
      [c_w  c_p] [dp] = - [c]
  is solved by block elimination: K a = R and K b = R_p with one factorisation, then
  dp = (c_w . a - c)/(c_p - c_w . b), dw = -a - dp b.  R_p = dR/dp is a central difference, exact (to
  rounding) because R is linear in P̄ and quadratic in V̄.

Dirichlet conditions are homogeneous on the increments: the residual is zeroed at their dofs and the tangent
gets unit diagonal there.  On failure the state and the loads are restored and ConvergenceError says why.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

from petsc4py import PETSc

import dolfinx.fem.petsc

from reproduction.errors import ConvergenceError
from reproduction.fem import compat


@dataclass(frozen=True)
class NewtonSettings:
    """Converged when ||R|| <= atol, or when ||dw|| <= step_rtol ||w|| after a solve with ||R|| <= 1e3 atol."""

    atol: float = 1e-9
    step_rtol: float = 1e-11
    max_iterations: int = 25
    divergence: float = 1e10


@dataclass
class NewtonReport:
    iterations: int
    residual_norms: list = field(default_factory=list)
    seconds: float = 0.0
    # bordered solves: d(parameter)/d(constraint target) along the solution path, from the last iteration
    dparameter: float = math.nan


def _mumps(ksp, prefix: str) -> None:
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("lu")
    pc.setFactorSolverType("mumps")
    ksp.setOptionsPrefix(prefix)
    ksp.setFromOptions()


class NewtonSolver:
    def __init__(self, model, settings: NewtonSettings = NewtonSettings()):
        self.model, self.settings = model, settings
        forms = model.forms
        self.A = dolfinx.fem.petsc.create_matrix(forms["tangent"])
        self.b = dolfinx.fem.petsc.create_vector(forms["residual"])
        self.dw = self.A.createVecRight()
        self.ksp = PETSc.KSP().create(model.comm)
        self.ksp.setOperators(self.A)
        _mumps(self.ksp, "balloon_newton_")
        self.x = compat.petsc_vector(model.w)
        self.timings = {"assemble": 0.0, "solve": 0.0, "iterations": 0}

    # --- assembly ------------------------------------------------------------------------------------
    @staticmethod
    def assemble_vector(form, out: PETSc.Vec) -> PETSc.Vec:
        """Assemble a linear form into `out` (zeroed first, ghost contributions summed); no bcs applied."""
        with out.localForm() as local:
            local.set(0.0)
        dolfinx.fem.petsc.assemble_vector(out, form)
        out.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return out

    def residual(self, out: PETSc.Vec | None = None) -> PETSc.Vec:
        b = self.assemble_vector(self.model.forms["residual"], self.b if out is None else out)
        compat.set_bc(b, self.model.bcs)
        return b

    def tangent(self) -> PETSc.Mat:
        self.A.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.A, self.model.forms["tangent"], bcs=self.model.bcs)
        self.A.assemble()
        return self.A

    def parameter_derivative(self, name: str, out: PETSc.Vec, h: float = 0.125) -> PETSc.Vec:
        """dR/dp for the load p = "P" or "V" at the current state (central difference, exact: R is quadratic)."""
        const = getattr(self.model, name)
        p0 = float(const.value)
        const.value = p0 + h
        self.residual(out)
        minus = out.duplicate()
        const.value = p0 - h
        self.residual(minus)
        const.value = p0
        out.axpy(-1.0, minus)
        out.scale(1.0 / (2 * h))
        minus.destroy()
        return out

    def _factor_and_solve(self, rhs, sol) -> None:
        t = time.perf_counter()
        self.ksp.solve(rhs, sol)
        reason = self.ksp.getConvergedReason()
        self.timings["solve"] += time.perf_counter() - t
        if reason < 0:
            raise ConvergenceError(f"MUMPS failed (KSP reason {reason}) at loads {self.model.loads}")

    def _update_ghosts(self) -> None:
        self.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)

    # --- Newton with fixed loads ------------------------------------------------------------------
    def solve(self) -> NewtonReport:
        """Solve R(w) = 0 at the model's current loads, starting from its current state."""
        s, model = self.settings, self.model
        start = time.perf_counter()
        saved = model.get_state()
        report = NewtonReport(iterations=0)
        try:
            for it in range(s.max_iterations + 1):
                t = time.perf_counter()
                norm = self.residual().norm()
                self.timings["assemble"] += time.perf_counter() - t
                report.residual_norms.append(norm)
                if not math.isfinite(norm) or norm > s.divergence:
                    raise ConvergenceError(self._message("residual is not finite or diverged", report))
                if norm <= s.atol:
                    break
                if it == s.max_iterations:
                    raise ConvergenceError(self._message(f"no convergence in {s.max_iterations} iterations", report))
                t = time.perf_counter()
                self.tangent()
                self.timings["assemble"] += time.perf_counter() - t
                self._factor_and_solve(self.b, self.dw)
                self.x.axpy(-1.0, self.dw)
                self._update_ghosts()
                report.iterations += 1
                self.timings["iterations"] += 1
                if norm <= 1e3 * s.atol and self.dw.norm() <= s.step_rtol * max(1.0, self.x.norm()):
                    report.residual_norms.append(self.residual().norm())
                    break
        except ConvergenceError:
            model.set_state(saved)
            raise
        model.remove_translation()
        report.seconds = time.perf_counter() - start
        return report

    # --- Newton with one load as unknown ---------------------------------------------------------------
    def solve_bordered(self, parameter: str,
                       constraint: Callable[[], tuple[float, PETSc.Vec, float]]) -> NewtonReport:
        """Solve R(w, p) = 0, c(w, p) = 0 for the state and the load p ("P" or "V").

        `constraint()` returns (c, c_w, c_p) at the model's current state and loads, c_w a PETSc Vec laid out
        like the state (its Dirichlet entries are ignored).  The report's `dparameter` is -1/(c_w . K^-1 R_p),
        i.e. dp/dc along the solution curve when c_p = 0 (for volume control: dP̄/dV_cav).
        """
        s, model = self.settings, self.model
        const = getattr(model, parameter)
        start = time.perf_counter()
        saved, saved_p = model.get_state(), float(const.value)
        report = NewtonReport(iterations=0)
        a, bvec, Rp, cw = self.dw, self.dw.duplicate(), self.b.duplicate(), self.b.duplicate()
        try:
            for it in range(s.max_iterations + 1):
                t = time.perf_counter()
                norm = self.residual().norm()
                c, cw_given, cp = constraint()
                cw.getArray()[:] = cw_given.getArray()
                compat.set_bc(cw, model.bcs)
                self.timings["assemble"] += time.perf_counter() - t
                report.residual_norms.append(math.hypot(norm, c))
                if not (math.isfinite(norm) and math.isfinite(c)) or norm > s.divergence:
                    raise ConvergenceError(self._message("residual is not finite or diverged", report))
                t = time.perf_counter()
                self.parameter_derivative(parameter, Rp)  # leaves R (in self.b) untouched
                self.tangent()
                self.timings["assemble"] += time.perf_counter() - t
                self._factor_and_solve(self.b, a)
                self._factor_and_solve(Rp, bvec)
                cwb = cw.dot(bvec)
                report.dparameter = -1.0 / cwb if cwb != 0 else math.inf
                if norm <= s.atol and abs(c) <= s.atol:
                    break
                if it == s.max_iterations:
                    raise ConvergenceError(self._message(f"no convergence in {s.max_iterations} iterations", report))
                dp = (cw.dot(a) - c) / (cp - cwb)
                self.x.axpy(-1.0, a)
                self.x.axpy(-dp, bvec)
                self._update_ghosts()
                const.value = float(const.value) + dp
                report.iterations += 1
                self.timings["iterations"] += 1
                step = math.sqrt(a.norm() ** 2 + (dp * bvec.norm()) ** 2)
                if norm <= 1e3 * s.atol and step <= s.step_rtol * max(1.0, self.x.norm()):
                    break
        except ConvergenceError:
            model.set_state(saved)
            const.value = saved_p
            raise
        finally:
            for vec in (bvec, Rp, cw):
                vec.destroy()
        model.remove_translation()
        report.seconds = time.perf_counter() - start
        return report

    def _message(self, why: str, report: NewtonReport) -> str:
        norms = ", ".join(f"{r:.3e}" for r in report.residual_norms)
        loads = ", ".join(f"{k}̄ = {v:.8g}" for k, v in self.model.loads.items())
        return f"Newton: {why} at {loads}; residual norms: [{norms}]"

    def seconds_per_iteration(self) -> float:
        n = self.timings["iterations"]
        return (self.timings["assemble"] + self.timings["solve"]) / n if n else math.nan


def cavity_volume_constraint(solver: NewtonSolver, target: float):
    """c(w) = V_cav(u) - target, for `solve_bordered` (volume control: passes limit points of P̄ and V̄)."""
    model = solver.model
    grad = solver.b.duplicate()

    def constraint():
        solver.assemble_vector(model.forms["cavity_gradient"], grad)
        return model.cavity_volume() - target, grad, 0.0

    return constraint
