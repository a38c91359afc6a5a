"""The linear solvers of the 3D model, chosen by `scene.fem.solver`: PETSc KSP configurations.

"direct": the MUMPS LDL^T factorisation (symmetric indefinite: the potential and pressure blocks are negative
  definite) with METIS ordering (its fill and memory per DOF: `benchmarks/bench_fem3d.py`, table `cost`), reused
  as the preconditioner of GMRES: a tangent is refactorised only
  when GMRES needed more than `REFRESH_ITERATIONS` iterations with the old factors (`ReusedFactorisation`), so a
  Newton solve along a path costs about one factorisation instead of one per iteration.
"iterative": for meshes too large to factorise.  GMRES preconditioned by a Schur-complement field split (PETSc's
  advice for saddle-point problems, PCFIELDSPLIT): the displacement block by algebraic multigrid (GAMG) with
  the six rigid motions as its near-null space, the Schur complement of the potential and pressures approximated
  by PETSc's "selfp" and factorised by MUMPS.  That block mixes the P2 potential's Laplacian in the DE layer with
  the P1 pressures' mass-like block (scaled by 1/K): GAMG on it needed 144 GMRES iterations on the coarse mesh at
  V̄ = 0 and more than 400 on twice its DOFs, where its factorisation gives 108 and 72 at a loaded state
  (docs/fem3d.md).  It holds a fraction of the unknowns, but it is the part that does not scale as multigrid
  does.  No factorisation of the whole tangent, hence no inertia count, and no shift-and-invert: the 3D
  detection refuses it (`eigen3d`).
"""

from __future__ import annotations

import numpy as np
from petsc4py import PETSc

from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.newton import mumps_ldlt
from reproduction.scene import LINEAR_SOLVERS

#: GMRES iterations with stale factors beyond which the next tangent is refactorised: on the coarse mesh (27 102
#: DOFs, one rank) an iteration with the old factors costs about 0.03 s and a factorisation 4-7 s, so a step's
#: few solves at 10-30 iterations each are cheaper than refactorising (the DE monolayer's detection: 3
#: factorisations instead of 7 with 8 here, the same crossing to 1e-14)
REFRESH_ITERATIONS = 30
LINEAR_RTOL = 1e-10  # of the Krylov solves inside Newton (quadratic convergence needs an accurate step)
#: the iterative solver's: Newton's residuals fall to 1e-9 from about 1e-3, so a step to 1e-8 of it keeps the
#: convergence quadratic to there (inexact Newton) at half the Krylov iterations of 1e-10
ITERATIVE_RTOL = 1e-8
#: the iterative solver's iteration limit: the small bilayer's tangent at P̄ = -0.3 takes 494 GMRES iterations
#: (269 before the mixed form's pointwise share K_pw, model3d; more GAMG smoothing or a threshold of 0.02 give
#: 333-375, not adopted on one case)
ITERATIVE_MAX_IT = 1000


def check(kind: str) -> None:
    if kind not in LINEAR_SOLVERS:
        raise InputError(f"linear solver {kind!r}: expected one of {', '.join(LINEAR_SOLVERS)}")


def configure_solver(ksp, kind: str, model, prefix: str) -> None:
    """Set `ksp` (operators already set) to the solver `kind` for the model's tangent."""
    check(kind)
    ksp.setOptionsPrefix(prefix)
    ksp.setType("gmres")
    ksp.setTolerances(rtol=ITERATIVE_RTOL if kind == "iterative" else LINEAR_RTOL, atol=1e-14,
                      max_it=ITERATIVE_MAX_IT if kind == "iterative" else 50)
    ksp.setGMRESRestart(200 if kind == "iterative" else 50)
    pc = ksp.getPC()
    if kind == "direct":
        mumps_ldlt(pc, prefix, metis=True)
    else:
        _fieldsplit(ksp, model, prefix)
    ksp.setFromOptions()


def _fieldsplit(ksp, model, prefix: str) -> None:
    """Schur field split: displacement | potential and pressures, GAMG on the first, MUMPS on the Schur block of
    the second (module docstring)."""
    pc = ksp.getPC()
    n = model.n_owned
    start = model.W.dofmap.index_map.local_range[0] * model.W.dofmap.index_map_bs
    u = np.sort(model.node_dofs[: model.n_owned_nodes].ravel())
    rest = np.setdiff1d(np.arange(n), u)
    comm = model.comm
    rigid = _orthonormal(model.rigid_vectors(), model)  # zero outside the displacement dofs
    if rest.size == 0 and comm.allreduce(rest.size) == 0:
        ksp.getOperators()[0].setNearNullSpace(PETSc.NullSpace().create(vectors=rigid, comm=comm))
        pc.setType("gamg")
        return
    pc.setType("fieldsplit")
    is_u = PETSc.IS().createGeneral((u + start).astype(np.int32), comm=comm)
    is_u.setBlockSize(3)  # (x, y, z) of each node together: GAMG aggregates nodes, not components
    # the near-null space must reach GAMG on the displacement block: PCFIELDSPLIT reads it from the block's IS;
    # restricted to it the rigid motions stay orthonormal (they vanish on the other dofs)
    restricted = []
    for v in rigid:
        sub = v.getSubVector(is_u)
        restricted.append(sub.copy())
        v.restoreSubVector(is_u, sub)
    is_u.compose("nearnullspace", PETSc.NullSpace().create(vectors=restricted, comm=comm))
    pc.setFieldSplitIS(("u", is_u), ("c", PETSc.IS().createGeneral((rest + start).astype(np.int32), comm=comm)))
    opts = PETSc.Options()  # by name: the enums' spelling differs between petsc4py 3.18 and 3.22
    opts[f"{prefix}pc_fieldsplit_type"] = "schur"
    opts[f"{prefix}pc_fieldsplit_schur_fact_type"] = "full"
    opts[f"{prefix}pc_fieldsplit_schur_precondition"] = "selfp"
    for field in ("u", "c"):
        opts[f"{prefix}fieldsplit_{field}_ksp_type"] = "preonly"
    opts[f"{prefix}fieldsplit_u_pc_type"] = "gamg"
    opts[f"{prefix}fieldsplit_c_pc_type"] = "lu"  # the potential and pressures' Schur block: module docstring
    opts[f"{prefix}fieldsplit_c_pc_factor_mat_solver_type"] = "mumps"


def _orthonormal(vectors, model) -> list:
    """The vectors orthonormalised (modified Gram-Schmidt), as PETSc's null spaces require."""
    out = []
    for v in vectors:
        w = v.copy()
        for q in out:
            w.axpy(-w.dot(q), q)
        w.scale(1.0 / w.norm())
        out.append(w)
    return out


class ReusedFactorisation:
    """A KSP whose preconditioner (the factorisation) is kept across operator changes until GMRES needs more
    than REFRESH_ITERATIONS iterations; `solve` then refactorises the current operator once and solves again."""

    def __init__(self, ksp, kind: str):
        self.ksp, self.kind = ksp, kind
        self.factorisations = 0
        self.stale = True  # the next solve factorises
        self.iterations = 0

    def solve(self, rhs, sol) -> None:
        ksp = self.ksp
        if self.kind != "direct":
            ksp.solve(rhs, sol)
            self._check()
            return
        for _ in range(2):
            ksp.getPC().setReusePreconditioner(not self.stale)
            if self.stale:
                self.factorisations += 1
            ksp.solve(rhs, sol)
            its, reason = ksp.getIterationNumber(), ksp.getConvergedReason()
            self.iterations += its
            fresh, self.stale = self.stale, False
            if reason > 0 and its <= REFRESH_ITERATIONS:
                return
            if reason > 0:
                self.stale = True  # converged, but slowly: refactorise next time
                return
            if fresh:
                break
            self.stale = True  # the old factors did not converge: refactorise and try once more
        self._check()

    def _check(self) -> None:
        reason = self.ksp.getConvergedReason()
        if reason < 0:
            raise ConvergenceError(f"{self.kind} linear solve failed (KSP reason {reason}, "
                                   f"{self.ksp.getIterationNumber()} iterations)")
