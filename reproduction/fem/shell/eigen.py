"""The smallest eigenvalues of the 3D tangent and the spherical-harmonic degree of each eigenvector.

K x = lambda M x with K the tangent of the shell model (pressure and voltage held) without the pins and M the
displacement mass, restricted to the M-orthogonal complement of the six rigid motions (`ShellModel.rigid_vectors`,
deflated by SLEPc before every solve), as the axisymmetric solver deflates its translation (docs/fem.md).

* The fixed potential dofs (unit diagonal in K, no mass), the free potential and the pressure dofs (no mass)
  are infinite eigenvalues, never found by shift-and-invert.  Eliminating them leaves the condensed stiffness.
* Shift-and-invert at a small negative sigma (K is singular along the rigid motions before deflation), MUMPS
  LDL^T.  Its inertia counts the eigenvalues below sigma: n_neg(K - sigma M) = n_free_potential + n_pressure +
  n_below, the potential block (-eps J C^-1, concave) and the pressure block (-M_p/K) being negative definite
  (Haynsworth inertia additivity); reported as `n_unstable`.
* Each eigenvector's u_R = u . e_R on the outer surface nodes is fitted by real spherical harmonics of degree
  <= MAX_DEGREE (least squares, `reproduction.physics.harmonics`); its degree is the one holding most of the norm.  A
  mode that barely moves the surface radially (radial share of the surface displacement below 1/2: the
  toroidal, twisting modes that the axisymmetric model cannot have, whose stiffness the pressure hardly changes)
  gets degree TANGENTIAL.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from reproduction.errors import InputError
from reproduction.fem import compat
from reproduction.fem.axisymmetric.eigen import ShiftInvertSolver
from reproduction.fem.axisymmetric.mesh import OUTER
from reproduction.physics import harmonics

MAX_DEGREE = 12
TANGENTIAL = -1  # the degree given to modes whose surface displacement is mostly tangential


@dataclass
class ShellPair:
    value: float
    degree: int  # dominant spherical-harmonic degree of u_R on the outer surface (TANGENTIAL: mostly tangential)
    purity: float  # share of the squared norm of u_R in that degree
    radial_share: float  # sum u_R^2 / sum |u|^2 over the outer surface nodes
    vector: np.ndarray  # owned W-values, M-orthogonal to the rigid motions, u_R of unit RMS on the outer surface
    coefficients: np.ndarray  # c_lk of u_R, degrees 0..MAX_DEGREE (same normalisation)


@dataclass
class ShellSpectrum:
    pairs: list  # ShellPair, by increasing value
    n_unstable: int  # eigenvalues below the shift (MUMPS inertia)
    seconds: float

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.pairs])

    def of_degree(self, l: int) -> list:
        return [p for p in self.pairs if p.degree == l]


class OuterSurfaceHarmonics:
    """Least-squares spherical-harmonic coefficients of u_R on the outer surface nodes of a model (all ranks)."""

    def __init__(self, model, max_degree: int = MAX_DEGREE):
        self.model, self.max_degree = model, max_degree
        self.nodes = model.owned_surface_nodes(OUTER)
        X = model.node_X[self.nodes]
        self.normal = X / np.linalg.norm(X, axis=1)[:, None]
        A = harmonics.real_harmonics(self.normal, max_degree)
        self._A = A
        self.gram = model.comm.allreduce(A.T @ A, op=MPI.SUM)
        self.n_nodes = model.comm.allreduce(len(self.nodes), op=MPI.SUM)

    def radial(self, values: np.ndarray) -> np.ndarray:
        """u_R at the owned outer nodes for local W-values (u . X/|X|, the reference normal)."""
        u = self.model.displacement(values)[self.nodes]
        return np.einsum("ij,ij->i", u, self.normal)

    def coefficients(self, values: np.ndarray) -> np.ndarray:
        """c_lk of u_R (degrees 0..max_degree)."""
        rhs = self.model.comm.allreduce(self._A.T @ self.radial(values), op=MPI.SUM)
        return harmonics.fit(self.gram, rhs)

    def radial_share(self, values: np.ndarray) -> float:
        """sum u_R^2 / sum |u|^2 over the outer nodes: 1 for a purely radial surface motion, 0 for a twist."""
        u = self.model.displacement(values)[self.nodes]
        r = np.einsum("ij,ij->i", u, self.normal)
        radial, total = (self.model.comm.allreduce(float(v), op=MPI.SUM) for v in (r @ r, np.sum(u * u)))
        return radial / total if total > 0 else 0.0

    def rms(self, values: np.ndarray) -> float:
        """Root mean square of u_R over the outer nodes."""
        r = self.radial(values)
        return float(np.sqrt(self.model.comm.allreduce(float(r @ r), op=MPI.SUM) / self.n_nodes))


class ShellEigenSolver(ShiftInvertSolver):
    """The shell model's `nev` eigenvalues nearest to a small negative shift, the rigid motions deflated, each
    eigenvector's spherical-harmonic degree read."""

    def __init__(self, model, nev: int = 30, shift: float = -1e-3, tol: float = 1e-8, solver: str = "direct",
                 prefix: str = "shell_eigen_"):
        if solver != "direct":
            raise InputError(f"3D eigenvalues with the {solver!r} linear solver: shift-and-invert factorises "
                             "K - sigma M, so the detection needs fem.solver = 'direct'")
        super().__init__(model, model.bcs_free_rigid, nev, shift, tol, prefix, metis=True, massless=("phi", "p"))
        self.harmonics = OuterSurfaceHarmonics(model)

    def solve(self) -> ShellSpectrum:
        """Eigenpairs of the tangent at the model's current state (an equilibrium), by increasing value."""
        start = time.perf_counter()
        pairs = []
        for lam, vr in self.eigensolve(self.model.rigid_vectors()):
            vec = vr.getArray().copy()
            local = self._local(vr)
            scale = self.harmonics.rms(local)
            if scale > 0:
                vec /= scale
                local /= scale
            c = self.harmonics.coefficients(local)
            degree, share = harmonics.dominant_degree(c)
            radial = self.harmonics.radial_share(local)
            pairs.append(ShellPair(float(lam), degree if radial >= 0.5 else TANGENTIAL, share, radial, vec, c))
        pairs.sort(key=lambda p: p.value)
        return ShellSpectrum(pairs, self.n_unstable(), time.perf_counter() - start)

    def _local(self, vec: PETSc.Vec) -> np.ndarray:
        """Owned and ghost values of a W-vector (the ghosts read from their owners)."""
        f = fem.Function(self.model.W)
        compat.petsc_vector(f).getArray()[:] = vec.getArray()
        f.x.scatter_forward()
        return f.x.array.copy()
