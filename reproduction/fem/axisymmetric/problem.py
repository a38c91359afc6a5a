"""The balloon model seen through the continuation's problem interface (`reproduction.continuation.Problem`).

The state x is the array of owned entries of the model's unknown w = (u[, phi_inh]) (the vertical translation
held by the model's pin); the parameter p is one load, P̄ or V̄, the other held at its current value.

* residual, dF/dp: assembled by the model's `NewtonSolver` (Dirichlet entries zero, so every increment keeps
  the boundary conditions); dR/dP̄ = -dV_cav/dw is the cavity-volume gradient (one facet assembly), dR/dV̄ the
  model's central difference (exact: R is quadratic in V̄).
* jacobian: one assembly and one MUMPS factorisation per call, reused for all the right-hand sides (the
  bordered corrector's two solves, the inverse subspace iteration's block, solved together in one process); the
  KSP keeps MUMPS's symbolic analysis between calls.
* inner product: <a, b> = a^T M b / |B_0| with M the displacement mass of weight 2 pi rho and |B_0| the
  volume of the wall, i.e. the mean of u_a . u_b over the solid (mesh independent; the potential, slaved to
  u, carries no weight); a step ds is a root-mean-square displacement (in R_o) combined with dP̄.
  Reductions are over the model's communicator.
* residual norm: the Euclidean norm of the assembled residual (the model's Newton tolerance).
* observables: P̄, V̄, A (Section 5.3, unsigned) and A_signed (with the problem's `sign`), lambda_i min/max on
  the inner surface, the mean inner stretch (V_cav/V_cav(0))^(1/3), the cavity volume, the energy, the outer
  radii, the Legendre coefficients c_1..c_8 of u_R on the outer surface (a signed measure of each mode), the
  wall thickness min/max along the polar angle and the pole gap (the cavity's height on the axis).
* eigenvalues and stability (`stability`): the `track` lowest of the `nev` eigenvalues nearest zero of the
  pressure-controlled tangent, and the observable n_unstable, the number of its negative eigenvalues (stability
  under the branch's control).  At a point the continuation has just factorised (its corrector does at every new
  point with `reuse_factorisation`) both come from that factorisation: the LDL^T inertia and inverse subspace
  iteration from the previous point's eigenvectors; elsewhere, and where the two disagree, from the model's SLEPc
  solver (`eigen.EigenSolver`, made on first use), which also gives the null vector and the Legendre mode of
  each eigenvector (`spectrum`).

`model_for(scene)` builds the model a scene describes and `ramp` brings one load to its value by natural
continuation (the fixed load of a path, before the path itself is followed), counting nothing on the way
(`uncounted`).
"""

from __future__ import annotations

import math
import time

import dolfinx.fem.petsc
import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

from reproduction import continuation
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem import compat
from reproduction.fem.axisymmetric import controls
from reproduction.fem.axisymmetric.eigen import (
    EigenSolver,
    free_potential_count,
    inverse_subspace,
    legendre_coefficients,
)
from reproduction.fem.axisymmetric.mesh import INNER, OUTER
from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions
from reproduction.fem.newton import NewtonSolver

LEGENDRE_COLUMNS = 8


def model_for(scene, comm=MPI.COMM_WORLD, mesh=None):
    """The axisymmetric model of a scene: its geometry and material, K/mu and mesh (`scene.fem`; `mesh`, a name
    or a `mesh.Density`, overrides it), with potential unknowns only if the scene has an electric field."""
    options = ModelOptions(kappa=scene.fem.K, mesh=scene.fem.mesh if mesh is None else mesh,
                           electric=scene.has_electric_field)
    return BalloonModel(scene.geometry, scene.material, options, comm)


class BalloonProblem:
    """F(x, p) = R(w; P̄, V̄) with p = the load named `parameter` ("P" or "V").

    track: how many of the lowest eigenvalues the continuation sees (its step control); nev: how many eigenpairs
    SLEPc computes (default max(4, 2 track)); the spectrum, and n_unstable with it, is computed at every point
    when either is set.  sign: the sign of the branch (of delta A or of the null vector), recorded as A_signed.
    holds: controls among "Q", "gas", "volume" (reservoir: v̄_res of gas control) whose unstable counts are
    recorded too, as n_unstable_Q, ... (`fem.controls`)."""

    def __init__(self, model, parameter: str = "P", newton=None, track: int = 2, nev: int | None = None,
                 sign: float | None = None, holds=(), reservoir: float = 0.0):
        self._set_up(model, parameter, newton or NewtonSolver(model), track, nev or max(4, 2 * track),
                     2 * math.pi * model.scalar("rho"))
        self.sign, self.holds, self.reservoir = sign, tuple(holds), float(reservoir)
        self.inertia = bool(track or nev)
        self._translation = model.translation_vector().getArray()[: model.n_owned].copy()
        self.counts["ritz"], self.seconds["ritz"] = 0, 0.0  # subspace iterations
        self._factored = None  # (x, loads, assembly count) of the tangent in the Newton KSP
        self._solved = None  # the assembly count of the tangent the Newton KSP holds factorised
        self._ritz = None  # (x, loads, eigenvalues, n_unstable, eigenvectors) of the last stability answer
        self._free_potential = None

    def _set_up(self, model, parameter: str, newton, track: int, nev: int, volume: float) -> None:
        """What the axisymmetric and the 3D problem hold alike: the model, the load `parameter`, the Newton solver,
        how many eigenvalues are tracked and computed (the eigen-solver made on first use), the displacement mass M
        and the wall's volume of the inner product, work vectors and the counters of the work done."""
        if parameter not in ("P", "V"):
            raise InputError(f"continuation parameter {parameter!r}: expected 'P' or 'V'")
        self.model, self.parameter, self.newton = model, parameter, newton
        self.track, self.nev = track, nev
        self._eigen = None
        self.M = dolfinx.fem.petsc.assemble_matrix(model.forms["mass"])
        self.M.assemble()
        self.volume = volume
        self._a, self._b, self._c = self.M.createVecRight(), self.M.createVecLeft(), self.M.createVecRight()
        self._rhs, self._sol = self.newton.b.duplicate(), self.newton.b.duplicate()
        # assembly, factorisation and solves; SLEPc eigen-solves
        self.counts = {"residual": 0, "factorisations": 0, "solves": 0, "eigen": 0}
        self.seconds = {"newton": 0.0, "eigen": 0.0}
        self._last_spectrum = None  # (x, loads, Spectrum): a second request at the same state is not solved again

    @property
    def eigen(self):
        """The SLEPc solver of the tangent (made on first use)."""
        if self._eigen is None:
            self._eigen = EigenSolver(self.model, nev=self.nev)
        return self._eigen

    def with_parameter(self, parameter: str) -> "BalloonProblem":
        """The same model, solvers and caches with the other load as parameter."""
        other = object.__new__(type(self))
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
        start = time.perf_counter()
        self.load(x, p)
        self.counts["residual"] += 1
        r = self.newton.residual().getArray().copy()
        self.seconds["newton"] += time.perf_counter() - start
        return r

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
        start = time.perf_counter()
        self.load(x, p)
        self.newton.tangent()
        self._factored = (np.array(x, copy=True), self.model.loads, self.newton.assemblies)
        self.counts["factorisations"] += 1
        self.seconds["newton"] += time.perf_counter() - start
        return self.jacobian_solve

    def jacobian_solve(self, vectors) -> list[np.ndarray]:
        """Solve the last assembled tangent for each vector (the first solve after an assembly factorises).  In
        one process the vectors the factors already serve are solved together (MUMPS with a block of right-hand
        sides: the same numbers, about half the time of one solve each from two vectors on)."""
        start = time.perf_counter()
        ksp, rhs, sol = self.newton.ksp, self._rhs, self._sol
        vectors, out = list(vectors), []
        while vectors:
            if len(vectors) > 1 and self.model.comm.size == 1 and self._solved == self.newton.assemblies:
                out += self._block_solve(vectors)
                break
            rhs.getArray()[:] = vectors.pop(0)
            ksp.solve(rhs, sol)
            if ksp.getConvergedReason() < 0:
                raise ConvergenceError(f"MUMPS failed (KSP reason {ksp.getConvergedReason()}) at {self.model.loads}")
            self.counts["solves"] += 1
            out.append(sol.getArray().copy())
            self._solved = self.newton.assemblies  # the KSP holds the factors of that assembly
        self.seconds["newton"] += time.perf_counter() - start
        return out

    def _block_solve(self, vectors) -> list[np.ndarray]:
        """The vectors solved at once with the factors the KSP holds (one process)."""
        n = len(vectors[0])
        B = PETSc.Mat().createDense([n, len(vectors)], array=np.column_stack(vectors), comm=PETSc.COMM_SELF)
        X = PETSc.Mat().createDense([n, len(vectors)], comm=PETSc.COMM_SELF)
        X.setUp()
        self.newton.ksp.getPC().getFactorMatrix().matSolve(B, X)
        Y = X.getDenseArray().copy()
        B.destroy()
        X.destroy()
        if not np.all(np.isfinite(Y)):
            raise ConvergenceError(f"MUMPS failed (a block solve gave non-finite entries) at {self.model.loads}")
        self.counts["solves"] += len(vectors)
        return [Y[:, j] for j in range(Y.shape[1])]

    def inner(self, a, b) -> float:
        self._a.getArray()[:] = a
        self._c.getArray()[:] = b
        self.M.mult(self._a, self._b)
        return float(self._b.dot(self._c)) / self.volume

    # --- what a branch records -----------------------------------------------------------------------------
    def observables(self, x, p) -> dict:
        model = self.model
        stability = {"n_unstable": self.stability(x, p)[1]} if self.inertia else {}
        for hold in self.holds:  # the same state under charge, gas or volume control (fem/axisymmetric/controls.py)
            stability[f"n_unstable_{hold}"] = controls.unstable_count(self, x, p, (hold,), self.reservoir)
        self.load(x, p)
        model.remove_translation()  # A and u_R refer to the state with int rho u_2 dX = 0
        lo, hi = model.inner_stretches()
        r_lo, r_hi = model.outer_radii()
        theta, uR = model.radial_profile(model.w.x.array, OUTER)
        c = legendre_coefficients(theta, uR, LEGENDRE_COLUMNS)
        volume = model.cavity_volume()
        A = model.amplitude()
        signed = {} if self.sign is None else {"A_signed": math.copysign(A, self.sign)}
        out = {**model.loads, "A": A, **signed, "lambda_i_min": lo, "lambda_i_max": hi,
               "lambda_bar": model.mean_inner_stretch(volume), "cavity_volume": volume,
               "energy": model.energy(), "r_o_min": r_lo, "r_o_max": r_hi}
        out.update({f"c{m}": float(c[m]) for m in range(1, LEGENDRE_COLUMNS + 1)})
        _, h = self._wall_thickness()
        out.update({"thickness_min": float(h.min()), "thickness_max": float(h.max()),
                    "pole_gap": self._pole_gap(), **stability})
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
        """x_2(north inner pole) - x_2(south inner pole): the cavity's height on the axis, 0 at self-contact and
        negative once the poles have passed each other (the model has no contact, and a step may carry the gap
        across zero: signed, a stop at gap < pole_gap_min still sees it)."""
        model = self.model
        coords, d1, d2 = model.surface_dofs(INNER)
        a = model.w.x.array
        on_axis = np.isclose(coords[:, 0], 0.0, atol=1e-12)
        poles = [(float(X), float(X + u)) for X, u in zip(coords[on_axis, 1], a[d2[on_axis]])]
        poles = [pole for part in model.comm.allgather(poles) for pole in part]  # (X_2, x_2) of each pole node
        return max(poles)[1] - min(poles)[1]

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
        self.seconds["eigen"] += spectrum.seconds
        self._last_spectrum = (np.array(x, copy=True), loads, spectrum)
        return spectrum

    def eigenvalues(self, x, p):
        if not self.track:
            return np.zeros(0)
        return self.stability(x, p)[0][: self.track]

    def stability(self, x, p) -> tuple[np.ndarray, int]:
        """(the `nev` eigenvalues of the tangent nearest zero, ascending; n_unstable, its negative eigenvalues).

        With eigenvalues tracked, at a point whose tangent the Newton KSP holds factorised (the continuation's
        corrector leaves it so at every new point), both come from that factorisation: n_unstable from the LDL^T
        inertia (the negative pivots less the potential's, Haynsworth) and the eigenvalues by inverse subspace
        iteration from the last point's eigenvectors (`eigen.inverse_subspace`): a few solves, no SLEPc.  SLEPc
        (`spectrum`) answers at the first point, elsewhere, and where the two disagree: the inertia changed by
        other than the number of Ritz values that changed sign (an eigenvalue came from outside the subspace) or
        the iteration did not converge; its eigenvectors start the next subspace."""
        self.load(x, p)
        loads, last = self.model.loads, self._ritz
        if last is not None and last[1] == loads and np.array_equal(last[0], x):
            return last[2], last[3]
        factored = self._holds_factorisation(x)
        inertia = self.unstable_from_factorisation() if factored else None
        answer = self._from_factorisation(last, inertia) if self.track and factored and last is not None else None
        if answer is None:
            spectrum = self.spectrum(x, p)
            answer = (spectrum.values, spectrum.n_unstable if inertia is None else inertia,
                      np.column_stack([q.vector for q in spectrum.pairs]))
        self._ritz = (np.array(x, copy=True), loads) + answer
        return answer[0], answer[1]

    def _holds_factorisation(self, x) -> bool:
        """Whether the Newton KSP holds the tangent of state x at the model's current loads factorised."""
        return (self._factored is not None and self._factored[1:] == (self.model.loads, self.newton.assemblies)
                and np.array_equal(self._factored[0], x))

    def solver_at(self, x, p):
        """`jacobian_solve` for the tangent at (x, p), factorised only if the KSP does not hold it already."""
        self.load(x, p)
        return self.jacobian_solve if self._holds_factorisation(x) else self.jacobian(x, p)

    def unstable_from_factorisation(self) -> int:
        """The negative eigenvalues of the factorised tangent on the pinned complement of the translation (the
        same count as on any complement, docs/fem.md): the negative pivots less those of the potential block."""
        if self._free_potential is None:
            self._free_potential = free_potential_count(self.model, self.model.bcs)
        if self._solved != self.newton.assemblies:  # not factorised since the last assembly
            self.jacobian_solve([np.zeros(self.model.n_owned)])
        return self.newton.negative_pivots() - self._free_potential

    def _from_factorisation(self, last, n_unstable: int) -> tuple | None:
        """(eigenvalues, n_unstable, eigenvectors) from the factorised tangent at the current state, or None
        where SLEPc must answer (see `stability`)."""
        start = time.perf_counter()
        comm = self.model.comm
        dot = lambda A, B: comm.allreduce(A.T @ B, op=MPI.SUM)
        fixed = self._fixed_dofs()
        mt = self._mass_block(self._translation[:, None])[:, 0]
        tmt = float(dot(self._translation[:, None], mt[:, None])[0, 0])

        def solve(B):
            B = B.copy()
            B[fixed] = 0.0  # the pinned system: with the pin's entry zeroed its solution solves K y = M v (docs/fem.md)
            return np.column_stack(self.jacobian_solve([B[:, j] for j in range(B.shape[1])]))

        def deflate(Y):
            return Y - np.outer(self._translation, dot(mt[:, None], Y)[0] / tmt)

        def pinned(Y):
            return Y - np.outer(self._translation, self._pin_values(Y))  # Z_pin = 0: K_pinned Z = K Z off the pin

        def rayleigh(Y):
            Z = pinned(Y)
            return dot(Z, self._matrix_block(self.newton.A, Z))

        def rounding(Y):
            # eps |z|^T |K| |z| for each column z: the rounding error of z^T K z, each product rounded once
            Z = np.abs(pinned(Y))
            absolute = self.newton.A.duplicate(copy=True)
            rows, cols, values = absolute.getValuesCSR()
            absolute.setValuesCSR(rows, cols, np.abs(values))
            absolute.assemble()
            bound = np.finfo(float).eps * np.diag(dot(Z, self._matrix_block(absolute, Z)))
            absolute.destroy()
            return bound

        ritz = inverse_subspace(last[4], self._mass_block, rayleigh, solve, deflate, dot, self.track,
                                rounding=rounding)
        self.counts["ritz"] += 1
        self.seconds["ritz"] += time.perf_counter() - start
        if not ritz.converged or len(ritz.values) != last[4].shape[1]:
            return None
        # Sylvester: the sign changes of the Ritz values must account for the change of the inertia
        if int(np.sum(ritz.values < 0)) - int(np.sum(last[2] < 0)) != n_unstable - last[3]:
            return None
        return ritz.values, n_unstable, ritz.vectors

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
        return vec - self._pin_values(vec[:, None])[0] * self._translation

    def _pin_values(self, Y: np.ndarray) -> np.ndarray:
        """The entries of the columns of Y at the pinned dof (on every rank)."""
        model = self.model
        if not hasattr(self, "_pin"):
            free = set(np.concatenate([bc.dof_indices()[0] for bc in model.bcs_free_translation]).tolist())
            self._pin = [d for bc in model.bcs for d in bc.dof_indices()[0].tolist()
                         if d not in free and d < model.n_owned]
        local = Y[self._pin[0]] if self._pin else np.zeros(Y.shape[1])
        return model.comm.allreduce(np.asarray(local, dtype=float), op=MPI.SUM)

    def _fixed_dofs(self) -> np.ndarray:
        """The owned dofs of every Dirichlet condition of Newton (the pin included)."""
        if not hasattr(self, "_fixed"):
            n = self.model.n_owned
            d = np.concatenate([bc.dof_indices()[0] for bc in self.model.bcs])
            self._fixed = np.unique(d[d < n])
        return self._fixed

    def _matrix_block(self, A, Y: np.ndarray) -> np.ndarray:
        """A Y column by column (owned entries)."""
        out = np.empty_like(Y)
        for j in range(Y.shape[1]):
            self._a.getArray()[:] = Y[:, j]
            A.mult(self._a, self._b)
            out[:, j] = self._b.getArray()
        return out

    def _mass_block(self, Y: np.ndarray) -> np.ndarray:
        return self._matrix_block(self.M, Y)


def uncounted(problem: BalloonProblem, parameter: str) -> BalloonProblem:
    """`problem` with the load `parameter` (its model, solvers and caches shared: `with_parameter`) recording no
    eigenvalues and no unstable counts, for a ramp or a state's shape that no one reads them from (each would be
    a SLEPc solve or an inverse subspace iteration per point)."""
    out = problem.with_parameter(parameter)
    out.track, out.inertia, out.holds = 0, False, ()
    return out


def ramp(problem: BalloonProblem, load: str, target: float, quiet: bool = True) -> np.ndarray:
    """The state with the load `load` ("P" or "V") brought from its current value to `target`, the other held
    (`natural_to`; its points are not kept, so nothing is counted there).  The problem is left at that state with
    its own parameter unchanged."""
    return natural_to(uncounted(problem, load), target, load, quiet)


def natural_to(problem, target: float, name: str, quiet: bool = True) -> np.ndarray:
    """The state with the problem's own parameter (`problem.p`, named `name`) brought from its current value to
    `target` by natural continuation (three steps at least, halved on failure); the problem is left there."""
    start = problem.p
    if target == start:
        return problem.state()
    span = abs(target - start)
    s = continuation.Settings(ds=span / 3, ds_max=span, ds_min=span * 1e-4, direction=1 if target > start else -1)
    result = continuation.natural(problem, problem.state(), start, target, s, label=f"{name} ramp", quiet=quiet)
    if result.status != "reached end":
        raise ConvergenceError(f"the {name} ramp to {target:g} stopped at {name} = {result.branch[-1].p:.6g}: "
                               f"{result.status}")
    x = result.branch.state(-1)
    problem.load(x, target)
    return x
