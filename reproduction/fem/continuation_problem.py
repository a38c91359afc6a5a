"""The balloon model seen through the continuation's problem interface (`reproduction.continuation.Problem`).

The state x is the array of owned entries of the model's unknown w = (u[, phi_inh]) (the vertical translation
held by the model's pin); the parameter p is one load, P̄ or V̄, the other held at its current value.

* residual, dF/dp: assembled by the model's `NewtonSolver` (Dirichlet entries zero, so every increment keeps
  the boundary conditions); dR/dP̄ = -dV_cav/dw is the cavity-volume gradient (one facet assembly), dR/dV̄ the
  model's central difference (exact: R is quadratic in V̄).
* jacobian: one assembly and one MUMPS factorisation per call, reused for all the right-hand sides (the
  bordered corrector's two solves); the KSP keeps MUMPS's symbolic analysis between calls.
* inner product: <a, b> = a^T M b / |B_0| with M the displacement mass of weight 2 pi rho and |B_0| the
  volume of the wall, i.e. the mean of u_a . u_b over the solid (mesh independent; the potential, slaved to
  u, carries no weight); a step ds is a root-mean-square displacement (in R_o) combined with dP̄.
  Reductions are over the model's communicator.
* residual norm: the Euclidean norm of the assembled residual (the model's Newton tolerance).
* observables: P̄, V̄, A (Section 5.3, unsigned; the sign of delta A is the caller's), lambda_i min/max on
  the inner surface, the mean inner stretch (V_cav/V_cav(0))^(1/3), the cavity volume, the energy, the outer
  radii, the Legendre coefficients c_1..c_8 of u_R on the outer surface (a signed measure of each mode), the
  wall thickness min/max along the polar angle and the pole gap (the cavity's height on the axis).
* eigenvalues / null vector: the model's SLEPc solver (`reproduction.fem.eigen.EigenSolver`): the
  `track` lowest of the eigenvalues nearest zero of the pressure-controlled tangent.
"""

from __future__ import annotations

import math

import numpy as np
from mpi4py import MPI

import dolfinx.fem.petsc

from reproduction.errors import ConvergenceError, InputError
from reproduction.fem import compat
from reproduction.fem.mesh import INNER, OUTER

LEGENDRE_COLUMNS = 8


class BalloonProblem:
    """F(x, p) = R(w; P̄, V̄) with p = the load named `parameter` ("P" or "V")."""

    def __init__(self, model, parameter: str = "P", newton=None, eigen=None, track: int = 2):
        from reproduction.fem.newton import NewtonSolver

        if parameter not in ("P", "V"):
            raise InputError(f"continuation parameter {parameter!r}: expected 'P' or 'V'")
        self.model, self.parameter = model, parameter
        self.newton = newton or NewtonSolver(model)
        self.eigen, self.track = eigen, track
        self.M = dolfinx.fem.petsc.assemble_matrix(model.forms["mass"])
        self.M.assemble()
        self.volume = 2 * math.pi * model.scalar("rho")
        self._a, self._b, self._c = self.M.createVecRight(), self.M.createVecLeft(), self.M.createVecRight()
        self._translation = model.translation_vector().getArray()[: model.n_owned].copy()
        self._rhs, self._sol = self.newton.b.duplicate(), self.newton.b.duplicate()
        if eigen is None and track:
            self.eigen = self._make_eigen()
        self.counts = {"residual": 0, "factorisations": 0, "solves": 0, "eigen": 0}
        self._last_spectrum = None  # (x, loads, Spectrum): a second request at the same state is not solved again

    def _make_eigen(self):
        from reproduction.fem.eigen import EigenSolver
        return EigenSolver(self.model, nev=max(4, 2 * self.track))

    def with_parameter(self, parameter: str) -> "BalloonProblem":
        """The same model, solvers and caches with the other load as parameter."""
        other = object.__new__(BalloonProblem)
        other.__dict__.update(self.__dict__)
        other.parameter = parameter
        return other

    # --- state and loads --------------------------------------------------------------------------------
    def load(self, x: np.ndarray, p: float) -> None:
        """Put (x, p) into the model."""
        self.model.set_state(x)
        self.model.set_loads(**{self.parameter: p})

    def state(self) -> np.ndarray:
        """The model's current state as x."""
        return self.model.get_state()

    @property
    def p(self) -> float:
        return float(getattr(self.model, self.parameter).value)

    # --- the interface ------------------------------------------------------------------------------------
    def residual(self, x, p):
        self.load(x, p)
        self.counts["residual"] += 1
        return self.newton.residual().getArray().copy()

    def residual_norm(self, r) -> float:
        return math.sqrt(self.model.comm.allreduce(float(np.dot(r, r)), op=MPI.SUM))

    def dF_dp(self, x, p):
        self.load(x, p)
        if self.parameter == "P":
            # R = dE/dw - P dV_cav/dw, so dR/dP = -dV_cav/dw: one assembly of a facet form
            v = self.newton.assemble_vector(self.model.forms["cavity_gradient"], self._rhs)
            compat.set_bc(v, self.model.bcs)
            return -v.getArray()
        return self.newton.parameter_derivative(self.parameter, self._rhs).getArray().copy()

    def jacobian(self, x, p):
        self.load(x, p)
        self.newton.tangent()
        self.counts["factorisations"] += 1
        ksp, rhs, sol = self.newton.ksp, self._rhs, self._sol

        def solve(vectors):
            out = []
            for r in vectors:
                rhs.getArray()[:] = r
                ksp.solve(rhs, sol)
                if ksp.getConvergedReason() < 0:
                    raise ConvergenceError(f"MUMPS failed (KSP reason {ksp.getConvergedReason()}) at "
                                           f"{self.model.loads}")
                self.counts["solves"] += 1
                out.append(sol.getArray().copy())
            return out

        return solve

    def inner(self, a, b) -> float:
        self._a.getArray()[:] = a
        self._c.getArray()[:] = b
        self.M.mult(self._a, self._b)
        return float(self._b.dot(self._c)) / self.volume

    # --- what a branch records -----------------------------------------------------------------------------
    def observables(self, x, p) -> dict:
        from reproduction.fem.eigen import legendre_coefficients

        model = self.model
        self.load(x, p)
        model.remove_translation()  # A and u_R refer to the state with int rho u_2 dX = 0
        lo, hi = model.inner_stretches()
        r_lo, r_hi = model.outer_radii()
        theta, uR = model.radial_profile(model.w.x.array, OUTER)
        c = legendre_coefficients(theta, uR, LEGENDRE_COLUMNS)
        volume = model.cavity_volume()
        out = {**model.loads, "A": model.amplitude(), "lambda_i_min": lo, "lambda_i_max": hi,
               "lambda_bar": model.mean_inner_stretch(volume), "cavity_volume": volume,
               "energy": model.energy(), "r_o_min": r_lo, "r_o_max": r_hi}
        out.update({f"c{m}": float(c[m]) for m in range(1, LEGENDRE_COLUMNS + 1)})
        _, h = self._wall_thickness()
        out.update({"thickness_min": float(h.min()), "thickness_max": float(h.max()),
                    "pole_gap": self._pole_gap()})
        self.load(x, p)  # back to the pinned state the continuation works with
        return out

    def _surface_radii(self, tag) -> dict:
        """{Theta: |x|} over the vertices of the outer (OUTER) or inner (INNER) surface for the model's current
        state (the structured mesh has the same angles on both), on every rank."""
        model = self.model
        X, x = model.surface_vertices(tag)
        theta = np.round(np.arctan2(X[:, 0], X[:, 1]), 7)
        r = np.hypot(x[:, 0], x[:, 1])
        theta = np.concatenate(model.comm.allgather(theta))
        r = np.concatenate(model.comm.allgather(r))
        return dict(zip(theta.tolist(), r.tolist()))

    def _wall_thickness(self) -> tuple[np.ndarray, np.ndarray]:
        """Outer minus inner |x|, vertex by vertex along the polar angle, for the model's current state."""
        outer, inner = self._surface_radii(OUTER), self._surface_radii(INNER)
        common = sorted(set(outer) & set(inner))
        return np.array(common), np.array([outer[t] - inner[t] for t in common])

    def _pole_gap(self) -> float:
        """x_2(north inner pole) - x_2(south inner pole): the cavity's height on the axis (0 at self-contact)."""
        model = self.model
        coords, d1, d2 = model.surface_dofs(INNER)
        a = model.w.x.array
        on_axis = np.isclose(coords[:, 0], 0.0, atol=1e-12)
        top = coords[on_axis, 1] + a[d2[on_axis]]
        north = model.comm.allreduce(top.max() if top.size else -np.inf, op=MPI.MAX)
        south = model.comm.allreduce(top.min() if top.size else np.inf, op=MPI.MIN)
        return float(north - south)

    def _centred(self, x, measure):
        """measure() of state x shifted so that int rho u_2 dX = 0 (the centre of the section at the origin)."""
        self.load(x, self.p)
        self.model.remove_translation()
        try:
            return measure()
        finally:
            self.load(x, self.p)

    def wall_thickness(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(Theta, current wall thickness) along the reference polar angle at state x."""
        return self._centred(x, self._wall_thickness)

    def surface_radius(self, x, surface: int = OUTER) -> tuple[np.ndarray, np.ndarray]:
        """(Theta, current distance |x| from the centre) along the outer (or inner) surface at state x."""
        radii = self._centred(x, lambda: self._surface_radii(surface))
        theta = np.array(sorted(radii))
        return theta, np.array([radii[t] for t in theta])

    def spectrum(self, x, p):
        """The eigen-solver's Spectrum at (x, p).  The last one is kept: asking again at the same state (the null
        vector at a located crossing whose spectrum was just read, `postbuckling.switch_run`) costs no solve."""
        self.load(x, p)
        loads, last = self.model.loads, self._last_spectrum
        if last is not None and last[1] == loads and np.array_equal(last[0], x):
            return last[2]
        self.counts["eigen"] += 1
        spectrum = self.eigen.solve()
        self._last_spectrum = (np.array(x, copy=True), loads, spectrum)
        return spectrum

    def eigenvalues(self, x, p):
        if not self.track:
            return np.zeros(0)
        return self.spectrum(x, p).values[: self.track]

    def null_vector(self, x, p) -> np.ndarray:
        """The eigenvector of the eigenvalue nearest zero, as x (the pin's dof set to 0), signed so that its
        dominant Legendre coefficient is positive (SLEPc's sign is arbitrary: +-phi name the same branch on
        every run)."""
        pair = min(self.spectrum(x, p).pairs, key=lambda q: abs(q.value))
        vec = np.array(pair.vector[: self.model.n_owned], copy=True) * (1.0 if pair.legendre[pair.mode] >= 0 else -1.0)
        # SLEPc works without the pin; the continuation's states have the pinned u_2 fixed: shift u_2 so that
        # the pinned dof is zero (a translation, a null vector of R's tangent).
        return self._pinned(vec)

    def _pinned(self, vec: np.ndarray) -> np.ndarray:
        """vec minus the translation that makes its pinned dof (in `bcs`, not in `bcs_free_translation`) zero."""
        model = self.model
        free = set(np.concatenate([bc.dof_indices()[0] for bc in model.bcs_free_translation]).tolist())
        pin = [d for bc in model.bcs for d in bc.dof_indices()[0].tolist() if d not in free and d < model.n_owned]
        shift = model.comm.allreduce(float(vec[pin[0]]) if pin else 0.0, op=MPI.SUM)
        return vec - shift * self._translation
