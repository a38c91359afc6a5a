"""The 3D shell model seen through the continuation's problem interface (`reproduction.continuation.Problem`).

`ShellProblem` is the axisymmetric `problem.BalloonProblem` with what differs in 3D: the states are
the owned entries of w = (u[, phi_inh], p_d[, p_e]) (the rigid motions held by the six pins); the inner product
is the mean of u_a . u_b over the wall (no axisymmetric weight); the Jacobian's factorisation is kept across
Newton iterations and points and used as GMRES's preconditioner until it goes stale (`linear3d`), or the
iterative solver is used; the eigen-solver is `eigen3d.ShellEigenSolver` (rigid motions deflated,
spherical-harmonic degrees); and the observables are those of a shell without an axis: P̄, V̄, lambda_bar,
lambda_i min/max on the inner surface, the energy, A (Section 5.3 on the outer surface nodes), the
spherical-harmonic energies of u_R on the outer surface by degree (`e0`..`e8`); no eigen-solve (a 3D one costs
as much as a few Newton solves: the detection asks for the spectrum where it needs it).  The residual, dF/dp,
the inner product and the spectrum cache are inherited.
"""

from __future__ import annotations

import time

import numpy as np
from mpi4py import MPI

from reproduction.fem.axisymmetric.mesh import OUTER
from reproduction.fem.axisymmetric.problem import BalloonProblem
from reproduction.fem.newton import NewtonSolver
from reproduction.fem.shell import linear as linear3d
from reproduction.fem.shell.eigen import OuterSurfaceHarmonics, ShellEigenSolver
from reproduction.fem.shell.model import Model3DOptions, ShellModel
from reproduction.physics import harmonics

#: degrees of u_R whose energies a branch records
RECORDED_DEGREES = 8


def model_for(scene, comm=MPI.COMM_WORLD, mesh=None, pressure: bool = True):
    """The 3D model of a scene: geometry, material, K/mu and mesh level (`mesh`, a name or a `Density3D`,
    overrides it), potential unknowns only if the scene has an electric field."""
    options = Model3DOptions(kappa=scene.fem.K, mesh=scene.fem.mesh if mesh is None else mesh,
                             electric=scene.has_electric_field, pressure=pressure)
    return ShellModel(scene.geometry, scene.material, options, comm)


class ShellProblem(BalloonProblem):
    """F(x, p) = R(w; P̄, V̄) of a `ShellModel`, p the load named `parameter`; `solver`: "direct" | "iterative"."""

    def __init__(self, model, parameter: str = "P", solver: str = "direct", track: int = 0, nev: int = 30):
        linear3d.check(solver)
        configure = lambda ksp: linear3d.configure_solver(ksp, solver, model, "shell_newton_")  # noqa: E731
        newton = NewtonSolver(model, linear_solver=configure)
        self._set_up(model, parameter, newton, track, nev, model.wall_volume)
        self.solver = solver
        self.linear = linear3d.ReusedFactorisation(self.newton.ksp, solver)
        self._harmonics = None

    @property
    def eigen(self):
        if self._eigen is None:
            self._eigen = ShellEigenSolver(self.model, nev=self.nev, solver=self.solver)
        return self._eigen

    def jacobian(self, x, p):
        start = time.perf_counter()
        self.load(x, p)
        self.newton.tangent()
        rhs, sol = self._rhs, self._sol
        self.seconds["newton"] += time.perf_counter() - start

        def solve(vectors):
            start = time.perf_counter()
            out = []
            for r in vectors:
                rhs.getArray()[:] = r
                self.linear.solve(rhs, sol)
                self.counts["solves"] += 1
                out.append(sol.getArray().copy())
            self.counts["factorisations"] = self.linear.factorisations
            self.seconds["newton"] += time.perf_counter() - start
            return out

        return solve

    # --- what a branch records ------------------------------------------------------------------------
    def observables(self, x, p) -> dict:
        model = self.model
        self.load(x, p)
        lo, hi = model.inner_stretches()
        volume = model.cavity_volume()
        out = {**model.loads, "lambda_bar": model.mean_inner_stretch(volume), "lambda_i_min": lo,
               "lambda_i_max": hi, "cavity_volume": volume, "energy": model.energy(), "A": self.amplitude()}
        energies = harmonics.degree_energies(self.outer_harmonics().coefficients(model.w.x.array))
        out.update({f"e{l}": float(e) for l, e in enumerate(energies[: RECORDED_DEGREES + 1])})
        return out

    def outer_harmonics(self):
        """The spherical-harmonic analysis of u_R on the outer surface (made on first use)."""
        if self._harmonics is None:
            self._harmonics = OuterSurfaceHarmonics(self.model)
        return self._harmonics

    def amplitude(self) -> float:
        """A = (max |u| - min |u|)/R_o over the outer surface nodes (Section 5.3, unsigned), the mean
        translation removed (it is not a change of shape)."""
        model = self.model
        nodes = model.owned_surface_nodes(OUTER)
        u = model.displacement()[nodes] - model.mean_translation()
        size = np.linalg.norm(u, axis=1)
        lo, hi = model._min_max(size)
        return (hi - lo) / model.geometry.R_o
