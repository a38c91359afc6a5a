"""The balloon model's residual, tangent and MUMPS factorisation, and Newton's method at fixed loads.

One matrix and one KSP (MUMPS LDL^T) serve every solve, so MUMPS keeps its symbolic analysis between
factorisations; the inertia of the last factorisation (`negative_pivots`) counts the unstable directions.  They
serve `solve()` (loads fixed, R(w) = 0) and the continuation's corrector (`reproduction.fem.axisymmetric.problem`, whose
bordered system, with one load an unknown, is solved by `reproduction.continuation.bordered_newton`).
`parameter_derivative` gives dR/dp for p = P̄ or V̄ by a central difference, exact (to rounding) because R is
linear in P̄ and quadratic in V̄.

Dirichlet conditions are homogeneous on the increments: the residual is zeroed at their dofs and the tangent
gets unit diagonal there.  On failure the state and the loads are restored and ConvergenceError says why.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import dolfinx.fem.petsc
from petsc4py import PETSc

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


def mumps_ldlt(pc, prefix: str, metis: bool = False) -> None:
    """PC: MUMPS LDL^T.  Every tangent here is symmetric (the second derivative of an energy, the Dirichlet rows
    and columns zeroed alike), so the symmetric factorisation serves and gives the inertia for free.  METIS
    ordering for the 3D meshes; MUMPS's own choice otherwise."""
    pc.setType("cholesky")
    pc.setFactorSolverType("mumps")
    opts = PETSc.Options()
    if metis:
        opts[f"{prefix}mat_mumps_icntl_7"] = 5
    opts[f"{prefix}mat_mumps_icntl_13"] = 1  # no ScaLAPACK root: the inertia is then available in parallel
    opts[f"{prefix}mat_mumps_icntl_24"] = 1  # null-pivot detection (PETSc's MatGetInertia requires it)


def _newton_ldlt(ksp) -> None:
    mumps_ldlt(ksp.getPC(), "balloon_newton_")
    ksp.setFromOptions()


class NewtonSolver:
    """Newton on R(w) = 0 at fixed loads, and the assembly and factorisation of the tangent the path solvers use.
    `linear_solver(ksp)` sets the KSP (its operator set) at the first tangent: by default MUMPS LDL^T."""

    def __init__(self, model, settings: NewtonSettings = NewtonSettings(), linear_solver=None):
        self.model, self.settings = model, settings
        # set at the first tangent, not here: MUMPS reads its options at its first factorisation, and PETSc's
        # debug builds (Debian 13) warn at exit about options that a solver made only to read states never used
        self._set_linear_solver = linear_solver or _newton_ldlt
        forms = model.forms
        self.A = dolfinx.fem.petsc.create_matrix(forms["tangent"])
        self.b = dolfinx.fem.petsc.create_vector(forms["residual"])
        self.dw = self.A.createVecRight()
        self.ksp = PETSc.KSP().create(model.comm)
        self.ksp.setOperators(self.A)
        self.ksp.setType("preonly")
        self.ksp.setOptionsPrefix("balloon_newton_")
        self.x = compat.petsc_vector(model.w)
        self.timings = {"assemble": 0.0, "solve": 0.0, "iterations": 0}
        self.assemblies = 0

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
        if self._set_linear_solver is not None:
            self._set_linear_solver(self.ksp)
            self._set_linear_solver = None
        self.assemblies += 1  # which tangent the KSP holds: a stability count read from it checks this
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

    def negative_pivots(self) -> int:
        """The number of negative eigenvalues of the last factorised tangent (Sylvester: those of D in LDL^T)."""
        n_neg, _, _ = self.ksp.getPC().getFactorMatrix().getInertia()
        return int(n_neg)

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

    def _message(self, why: str, report: NewtonReport) -> str:
        norms = ", ".join(f"{r:.3e}" for r in report.residual_norms)
        loads = ", ".join(f"{k}̄ = {v:.8g}" for k, v in self.model.loads.items())
        return f"Newton: {why} at {loads}; residual norms: [{norms}]"

    def seconds_per_iteration(self) -> float:
        n = self.timings["iterations"]
        return (self.timings["assemble"] + self.timings["solve"]) / n if n else math.nan
