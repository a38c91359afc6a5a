"""The smallest eigenvalues of the tangent stiffness and the Legendre mode of each eigenvector.

Generalised problem K x = lambda M x with K the tangent of the model (pressure and voltage held: the
stability operator of pressure control) and M the displacement-only mass (weight 2 pi rho), restricted to
int rho u_2 dX = 0 (eq. nonlin_sist, last line).

* Dirichlet dofs (axis, phi_inh outside the DE interior) have zero rows and columns in M and a unit diagonal
  in K, and the free potential dofs have no mass: all of them are infinite eigenvalues, never found by
  shift-and-invert.  Eliminating the potential leaves the condensed stiffness
  K_uu - K_uphi K_phiphi^-1 K_phiu (K_phiphi is negative definite).
* The rigid translation t = e_2 is an exact null vector of K without the pin.  Newton's pin would leave a
  spurious small positive eigenvalue (a translation with one node held, of Rayleigh quotient
  K_pin,pin / (t.M t), which falls with refinement), so the eigenproblem drops the pin and deflates t
  instead: SLEPc works in the M-orthogonal complement of t, which is exactly int rho u_2 dX = 0.
* K is singular there, so the shift is a small negative sigma; the MUMPS LDL^T inertia of K - sigma M counts
  the eigenvalues below sigma: n_neg = n_free_potential + n_below (Haynsworth inertia additivity).

The mode number m of an eigenvector is the dominant Legendre coefficient of u_R on the outer surface:
u_R(Theta) = sum_m c_m P_m(cos Theta) (on the inner surface if the mode moves it 10 times more).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import dolfinx.fem.petsc
import numpy as np
from mpi4py import MPI
from scipy.integrate import trapezoid
from slepc4py import SLEPc

from reproduction.fem.axisymmetric.mesh import INNER, OUTER
from reproduction.fem.newton import mumps_ldlt

MAX_LEGENDRE_MODE = 40
# The mode is read on the inner surface instead when it moves that surface this many times more: in thick
# walls the critical wrinkles live on the inner face and barely reach the outer one.
INNER_DOMINANCE = 10.0


@dataclass
class Eigenpair:
    value: float
    mode: int  # dominant Legendre mode on the outer surface
    purity: float  # share of the outer-surface L2 norm in that mode
    vector: np.ndarray  # owned W-values, M-orthogonal to the translation, max |u_R| = 1 on the surface read
    legendre: np.ndarray  # coefficients c_0..c_MAX_LEGENDRE_MODE (same normalisation)


@dataclass
class Spectrum:
    pairs: list  # Eigenpair, by increasing value
    n_unstable: int  # eigenvalues below the (small negative) shift (MUMPS inertia)
    seconds: float

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.pairs])

    def by_mode(self) -> dict:
        """m -> the eigenvalue of lowest |value| with that mode."""
        out = {}
        for p in sorted(self.pairs, key=lambda p: abs(p.value)):
            out.setdefault(p.mode, p.value)
        return out


def legendre_coefficients(theta: np.ndarray, uR: np.ndarray, max_mode: int = MAX_LEGENDRE_MODE) -> np.ndarray:
    """c_m = (2m+1)/2 int_0^pi u_R P_m(cos Theta) sin Theta dTheta by the trapezoid rule on the nodes."""
    x = np.cos(theta)
    P = np.polynomial.legendre.legvander(x, max_mode)  # (n, max_mode+1)
    w = np.sin(theta)
    integrand = P * (uR * w)[:, None]
    integral = trapezoid(integrand, theta, axis=0)
    return (2 * np.arange(max_mode + 1) + 1) / 2 * integral


def dominant_mode(c: np.ndarray) -> tuple[int, float]:
    """(m, share) of the Legendre expansion: energies c_m^2 2/(2m+1)."""
    e = c**2 * 2 / (2 * np.arange(len(c)) + 1)
    total = e.sum()
    m = int(np.argmax(e))
    return m, float(e[m] / total) if total > 0 else 0.0


def owned_fixed(model, bcs) -> np.ndarray:
    """Mask of the owned dofs of W that carry a Dirichlet condition in `bcs`."""
    fixed = np.zeros(model.n_owned, dtype=bool)
    for bc in bcs:
        d = bc.dof_indices()[0]
        fixed[d[d < model.n_owned]] = True
    return fixed


def free_massless_count(model, bcs, names: tuple[str, ...]) -> int:
    """The dofs of the fields `names` ("phi": the potential; "p": the 3D model's pressures) without a Dirichlet
    condition in `bcs`, over all ranks: the negative eigenvalues that these negative definite blocks, which carry
    no mass, add to the inertia of the tangent (Haynsworth)."""
    fixed = owned_fixed(model, bcs)
    count = 0
    for name in names:
        dofs = model.field_dofs(name)
        count += int(np.count_nonzero(~fixed[dofs[dofs < model.n_owned]]))
    return model.comm.allreduce(count, op=MPI.SUM)


def free_potential_count(model, bcs) -> int:
    """The potential dofs without a Dirichlet condition, over all ranks (`free_massless_count`)."""
    return free_massless_count(model, bcs, ("phi",))


@dataclass
class RitzPairs:
    """Eigenpairs of the tangent from `inverse_subspace`: values ascending, M-orthonormal vectors (columns)."""

    values: np.ndarray
    vectors: np.ndarray
    iterations: int
    converged: bool


def inverse_subspace(V: np.ndarray, mass, rayleigh, solve, deflate, dot, track: int, tol: float = 1e-8,
                     floor: float = 1e-2, max_iterations: int = 8, rounding=None) -> RitzPairs:
    """The eigenpairs K z = theta M z nearest zero, by inverse subspace iteration from the columns of V (the
    previous point's vectors: along a branch they change little, so one or two iterations suffice).

    Each iteration: Y = K^-1 M V (`solve`, with the factorisation the continuation already made at this point),
    the null direction removed (`deflate`), Y made M-orthonormal (Cholesky QR twice, `dot(A, B)` = A^T B over
    all ranks), then Rayleigh-Ritz with the assembled K (`rayleigh(Y)` = Y^T K Y): theta = its
    eigenvalues.  The Ritz
    values approach the eigenvalues from the subspace's side, with errors squared of the vectors'.  Converged
    when the values read (the `track` lowest, and the `track` nearest zero) move by less than
    tol max(|theta|, floor) in one iteration, or when what is left of their change, extrapolated from the last
    two changes (linear convergence at a rate below 1/2), is below that bound, or, with `rounding` (columns ->
    a bound on the rounding error of each column's Rayleigh quotient), when their change no longer falls (at
    least half the change before) and is below that bound: the values are then as settled as the arithmetic
    resolves (for the stiff tangent of a nearly incompressible wall about 1e-8 on the paper mesh, above
    tol max(|theta|, floor) for the eigenvalues near zero).
    `mass(Y)` = M Y.  Columns are owned entries (MPI: the reductions are in `dot`)."""
    theta_old, change_old, near_old, MV = None, None, None, mass(V)
    for it in range(1, max_iterations + 1):
        Y = deflate(solve(MV))
        MY = mass(Y)
        for _ in range(2):  # M-orthonormal by Cholesky QR, twice (CholQR2: the second pass repairs the first)
            B = dot(Y, MY)
            try:
                to_orthonormal = np.linalg.inv(np.linalg.cholesky((B + B.T) / 2).T)
            except np.linalg.LinAlgError:  # columns dependent to rounding: let SLEPc answer
                return RitzPairs(np.zeros(0), Y, it, False)
            Y, MY = Y @ to_orthonormal, MY @ to_orthonormal
        A = rayleigh(Y)
        theta, W = np.linalg.eigh((A + A.T) / 2)
        V, MV = Y @ W, MY @ W
        near = np.union1d(np.argsort(np.abs(theta))[:track], np.arange(min(track, len(theta))))
        if theta_old is not None:
            change = np.abs(theta[near] - theta_old[near])
            bound = tol * np.maximum(np.abs(theta[near]), floor)
            if not np.array_equal(near, near_old):
                change_old = None  # other values are read now: no rate yet
            # linear convergence at the rate q = change / the change before: what is left is q / (1 - q) change
            rate = change / np.maximum(change_old, 1e-300) if change_old is not None else np.ones_like(change)
            left = np.where(rate < 0.5, change * rate / (1 - np.minimum(rate, 0.5)), np.inf)
            settled = (change <= bound) | (left <= bound)
            if not np.all(settled) and rounding is not None and change_old is not None:
                settled |= (rate >= 0.5) & (change <= rounding(V[:, near]))
            if np.all(settled):
                return RitzPairs(theta, V, it, True)
            change_old = change
        theta_old, near_old = theta, near
    return RitzPairs(theta, V, max_iterations, False)


class ShiftInvertSolver:
    """SLEPc shift-and-invert for the `nev` eigenvalues of K x = lambda M x nearest a small negative `shift`: K the
    model's tangent, M its displacement mass, both under `bcs`; MUMPS LDL^T factorises K - shift M and its inertia
    counts the eigenvalues below the shift (`n_unstable`: the negative pivots less those of the free dofs of the
    massless fields `massless`).  The axisymmetric and the 3D solvers differ only in what they deflate and how
    they read an eigenvector."""

    def __init__(self, model, bcs, nev: int, shift: float, tol: float, prefix: str, metis: bool = False,
                 massless: tuple[str, ...] = ("phi",)):
        self.model, self.nev, self.bcs = model, nev, bcs
        self.n_massless = free_massless_count(model, bcs, massless)
        forms = model.forms
        self.K = dolfinx.fem.petsc.create_matrix(forms["tangent"])
        self.M = dolfinx.fem.petsc.assemble_matrix(forms["mass"], bcs=bcs, diagonal=0.0)
        self.M.assemble()
        eps = SLEPc.EPS().create(model.comm)
        eps.setOperators(self.K, self.M)
        eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
        eps.setDimensions(nev, max(2 * nev + 1, nev + 15))
        eps.setTarget(shift)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
        eps.setTolerances(tol, 200)
        st = eps.getST()
        st.setType(SLEPc.ST.Type.SINVERT)
        st.setShift(shift)
        ksp = st.getKSP()
        ksp.setType("preonly")
        mumps_ldlt(ksp.getPC(), f"{prefix}st_", metis=metis)
        eps.setOptionsPrefix(prefix)
        eps.setFromOptions()
        self.eps = eps

    def assemble(self) -> None:
        self.K.zeroEntries()
        dolfinx.fem.petsc.assemble_matrix(self.K, self.model.forms["tangent"], bcs=self.bcs)
        self.K.assemble()

    def eigensolve(self, deflation: list) -> list:
        """Assemble K at the model's current state and solve, in the complement of `deflation` (M-orthogonal);
        the converged (value, PETSc vector) pairs."""
        self.assemble()
        self.eps.setOperators(self.K, self.M)  # K changed in place: SLEPc must be told
        if deflation:
            self.eps.setDeflationSpace(deflation)  # SLEPc discards it after each solve
        self.eps.solve()
        out = []
        for i in range(self.eps.getConverged()):
            vr = self.K.createVecRight()
            out.append((self.eps.getEigenpair(i, vr).real, vr))
        return out

    def negative_pivots(self) -> int:
        F = self.eps.getST().getKSP().getPC().getFactorMatrix()
        return int(F.getInertia()[0])

    def n_unstable(self) -> int:
        """The eigenvalues below the shift: the negative pivots of the last factorisation less the massless
        fields' (Haynsworth)."""
        return self.negative_pivots() - self.n_massless


class EigenSolver(ShiftInvertSolver):
    """The axisymmetric model's eigenvalues nearest to 0, the translation deflated, each eigenvector's mode read."""

    def __init__(self, model, nev: int = 6, shift: float = -1e-3, tol: float = 1e-10, deflate: bool = True):
        """deflate=False keeps Newton's pin instead of deflating the translation (only to show the spurious
        eigenvalue the pin brings, see the module docstring)."""
        self.deflate = deflate
        super().__init__(model, model.bcs_free_translation if deflate else model.bcs, nev, shift, tol,
                         "balloon_eigen_")
        self.translation = model.translation_vector()

    def solve(self) -> Spectrum:
        """Eigenpairs of the tangent at the model's current state (assembled here)."""
        start = time.perf_counter()
        model = self.model
        pairs = []
        for lam, vr in self.eigensolve([self.translation] if self.deflate else []):
            vec = vr.getArray().copy()  # M-orthogonal to the translation already
            theta, uR = model.radial_profile(vec, OUTER)
            theta_i, uR_i = model.radial_profile(vec, INNER)
            if np.max(np.abs(uR_i)) > INNER_DOMINANCE * np.max(np.abs(uR)):
                theta, uR = theta_i, uR_i  # a mode localised on the inner face (thick walls)
            scale = np.max(np.abs(uR))
            if scale > 0:
                vec /= scale
                uR = uR / scale
            c = legendre_coefficients(theta, uR)
            m, share = dominant_mode(c)
            pairs.append(Eigenpair(float(lam), m, share, vec, c))
        pairs.sort(key=lambda p: p.value)
        return Spectrum(pairs, self.n_unstable(), time.perf_counter() - start)
