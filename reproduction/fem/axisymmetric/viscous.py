"""The viscoelastic axisymmetric balloon: Maxwell branches with the viscous state at the quadrature points.

Each branch k of a layer is a Gent spring (mu_k, the layer's G, bulk modulus kappa mu_k) on the elastic part
F_e,k = F F_v,k^-1 of the deformation (docs/viscoelastic.md, "Finite elements").  Its state is
C_v,k^-1 = F_v,k^-1 F_v,k^-T, which in axisymmetry has the components (rr, rz, zz) of the meridian plane and the
hoop component (theta theta): four numbers at each quadrature point of the layer's cells, held in a dolfinx
Function on a Quadrature element of the model's cell quadrature degree.  With the state frozen the branch energy

    W_k = -mu_k G/2 log(1 - (Ibar_1e - 3)/G) + kappa mu_k/2 (log J)^2,    Ibar_1e = J^(-2/3) tr(C C_v,k^-1),

is an ordinary hyperelastic energy of u (det F_v = 1, so J_e = J): the model's residual and tangent are those of
`BalloonModel` plus the branches', and the tangent with the state frozen is the instantaneous tangent (the
springs in parallel, eq. V-tangent), whose eigenvalues the detection reads.

The evolution law (eq. V-evolution: the dashpot's rate of deformation is the deviatoric stress of its spring over
2 eta_k) is integrated at each point by the backward-Euler exponential map (`relax`): with the trial elastic
left Cauchy-Green tensor b_e^tr = F C_v,n^-1 F^T (isochoric part), the isochoric elastic log stretches solve

    eps_a = eps_a^tr - h/(2 tau_k) f_G (exp(2 eps_a) - Ibar_1e/3),    f_G = 1/(1 - (Ibar_1e - 3)/G),

in the principal frame of b_e^tr (coaxial), then C_v^-1 = F^-1 b_e F^-T.  On the spherical path this is the
radial history's step s' = s + h ds/dt(s') in s = ln xi (eps = ln lambda - s).  The update is done in numpy,
vectorised over points, between assemblies (`ViscousBalloonModel.relax`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from reproduction.fem import compat, constitutive
from reproduction.fem.axisymmetric.mesh import DE, ELASTIC
from reproduction.fem.axisymmetric.model import CELL_QUADRATURE, BalloonModel, ModelOptions
from reproduction.physics.viscous import Viscoelastic
from reproduction.scene import Geometry, Material

__all__ = ["IDENTITY", "relax", "FemBranch", "ViscousBalloonModel"]

#: C_v^-1 = I in the stored components (rr, rz, zz, theta theta).
IDENTITY = np.array([1.0, 0.0, 1.0, 1.0])


def _local_solve(trial: np.ndarray, a: np.ndarray, inv_G: float, iterations: int = 50) -> np.ndarray:
    """eps with eps - trial + a f_G (exp(2 eps) - I/3) = 0 at every point (rows), I = sum exp(2 eps).

    The left side is the gradient, on the plane sum eps = 0, of the strictly convex 1/2 |eps - trial|^2 +
    a W_G(eps)/mu, so Newton with backtracking on the residual converges from the linearised solution."""
    eps = trial / (1.0 + 2.0 * a)[:, None]
    eye = np.eye(3)

    def residual(e):
        ex = np.exp(2.0 * e)
        I1 = ex.sum(axis=1)
        room = 1.0 - (I1 - 3.0) * inv_G
        f = np.where(room > 0.0, 1.0 / np.where(room > 0.0, room, 1.0), np.inf)
        return e - trial + (a * f)[:, None] * (ex - I1[:, None] / 3.0), ex, I1, f

    r, ex, I1, f = residual(eps)
    for _ in range(iterations):
        norm = np.max(np.abs(r), axis=1)
        if np.max(norm, initial=0.0) < 1e-14:
            break
        dev = ex - I1[:, None] / 3.0
        # d r_a / d eps_b = delta_ab + a [f' 2 e_b dev_a + f (2 e_a delta_ab - 2 e_b / 3)],  f' = f^2 / G
        stiffening = (f**2 * inv_G)[:, None, None] * dev[:, :, None] * 2.0 * ex[:, None, :]
        spring = f[:, None, None] * (2.0 * ex[:, :, None] * eye - 2.0 * ex[:, None, :] / 3.0)
        jac = eye + a[:, None, None] * (stiffening + spring)
        step = np.linalg.solve(jac, -r[:, :, None])[:, :, 0]
        scale = np.ones(len(eps))
        for _ in range(30):  # halve where the residual does not fall (or the Gent limit is passed)
            trial_eps = eps + scale[:, None] * step
            r_new, ex_new, I1_new, f_new = residual(trial_eps)
            worse = ~(np.max(np.abs(r_new), axis=1) < norm) & (norm > 1e-14)
            if not worse.any():
                break
            scale = np.where(worse, 0.5 * scale, scale)
        eps, r, ex, I1, f = trial_eps, r_new, ex_new, I1_new, f_new
    return eps


def relax(F: np.ndarray, cv_inv: np.ndarray, h: float, tau: float, G: float) -> tuple[np.ndarray, np.ndarray]:
    """One backward-Euler step of the evolution law (eq. V-evolution) at every point, by the exponential map.

    F: (n, 5) the components F_rr, F_rz, F_zr, F_zz of the meridian-plane gradient and the hoop stretch at the end of
    the step; cv_inv: (n, 4) C_v^-1 (rr, rz, zz, theta theta) at the start; h: the step (s); tau: the relaxation time
    (s); G: the Gent parameter (inf: neo-Hookean).  Returns (C_v^-1 at the end, (n, 4); the viscous log-strain
    increment eps^tr - eps, (n, 3), whose squared norm times mu_k tau_k 2/h is the energy dissipated in the step)."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # a Newton iterate past J = 0 gives NaN,
        return _relax(F, cv_inv, h, tau, G)                              # which the residual then refuses


def _relax(F, cv_inv, h, tau, G):
    Fp = F[:, :4].reshape(-1, 2, 2)
    hoop = F[:, 4]
    J = np.linalg.det(Fp) * hoop
    Cp = np.stack([cv_inv[:, [0, 1]], cv_inv[:, [1, 2]]], axis=1)
    bp = Fp @ Cp @ np.transpose(Fp, (0, 2, 1))
    b3 = hoop**2 * cv_inv[:, 3]
    iso = J ** (-2.0 / 3.0)
    vals, vecs = np.linalg.eigh(iso[:, None, None] * bp)
    trial = 0.5 * np.log(np.column_stack([vals, iso * b3]))
    trial -= trial.mean(axis=1, keepdims=True)  # the flow is isochoric: det C_v = 1 is kept to rounding
    inv_G = 0.0 if math.isinf(G) else 1.0 / G
    eps = _local_solve(trial, np.full(len(F), 0.5 * h / tau), inv_G)
    stretch2 = np.exp(2.0 * eps) / iso[:, None]
    b_new = vecs @ (stretch2[:, :2, None] * np.transpose(vecs, (0, 2, 1)))
    Finv = np.linalg.inv(Fp)
    c_new = Finv @ b_new @ np.transpose(Finv, (0, 2, 1))
    out = np.column_stack([c_new[:, 0, 0], 0.5 * (c_new[:, 0, 1] + c_new[:, 1, 0]), c_new[:, 1, 1],
                           stretch2[:, 2] / hoop**2])
    return out, trial - eps


@dataclass
class FemBranch:
    """One Maxwell branch on the mesh: its layer's cell tag, modulus mu (absolute, in mu^d), Gent G, time tau (s),
    the state `q` (C_v^-1 on the Quadrature space), the owned entries of q it updates (`index`, (points, 4)), its
    layer's owned cells, and the Constant scaling its share of the tangent (1: the instantaneous tangent)."""

    tag: int
    mu: float
    G: float
    tau: float
    q: fem.Function
    cells: np.ndarray
    index: np.ndarray
    scale: fem.Constant


class ViscousBalloonModel(BalloonModel):
    """`BalloonModel` with the Maxwell branches of `viscoelastic` (DE layer: moduli in mu^d; coating: in mu^e).

    `branches`: the FemBranch list (branches of zero modulus are left out); `viscous_state()` /
    `set_viscous_state()`: the branches' C_v^-1 as plain arrays; `relax(old, h)`: the state at the end of a step of h
    from `old` with the current displacement; `set_algorithmic(h)`: scale each branch's share of the tangent by
    1/(1 + h/tau_k) (the tangent of the step's update at small strain, for Newton within a step) or back to 1."""

    def __init__(self, geometry: Geometry, material: Material, viscoelastic: Viscoelastic,
                 options: ModelOptions | None = None, comm=MPI.COMM_WORLD):
        super().__init__(geometry, material, options or ModelOptions(), comm)
        self.viscoelastic = viscoelastic
        msh = self.msh
        self.Q = compat.function_space(msh, compat.quadrature_element(msh, CELL_QUADRATURE, 4))
        self.D = compat.function_space(msh, compat.quadrature_element(msh, CELL_QUADRATURE, 1))
        self.dissipation = fem.Function(self.D)  # energy dissipated per unit volume in the last step
        points = compat.quadrature_points(msh, CELL_QUADRATURE)

        # --- kinematics at the quadrature points (the same F as the model's energy) ---------------------------
        u = ufl.split(self.w)[0] if self.has_potential else self.w
        X = ufl.SpatialCoordinate(msh)
        F2 = ufl.Identity(2) + ufl.grad(u)
        hoop = 1 + u[0] / X[0]
        F = constitutive.axisymmetric_gradient(F2, hoop)
        self._kinematics = compat.point_expression(ufl.as_vector([F2[0, 0], F2[0, 1], F2[1, 0], F2[1, 1], hoop]),
                                                   points)
        weight = 2 * math.pi * X[0]
        J = ufl.det(F)
        C = F.T * F

        # --- the branches' energies, residuals and (scaled) tangents ---------------------------------------------
        v, dw = ufl.TestFunction(self.W), ufl.TrialFunction(self.W)
        residual = ufl.derivative(self.total_energy, self.w, v)
        tangent = ufl.derivative(residual, self.w, dw)
        energy = self.total_energy
        layers = []
        if geometry.has_de_layer:
            layers.append((DE, 1.0, material.Gd, viscoelastic.de))
        if geometry.has_elastic_layer:
            layers.append((ELASTIC, material.mu_ratio, material.Ge, viscoelastic.coating))
        cell_dofs = compat.cell_dofs(self.Q)
        n_cells = msh.topology.index_map(msh.topology.dim).size_local
        self.branches: list[FemBranch] = []
        self._d_index: dict = {}  # owned entries of `dissipation` in each layer with branches
        dissipated = 0
        for tag, modulus, G, items in layers:
            cells = self.cell_tags.find(tag)
            cells = cells[cells < n_cells].astype(np.int32)
            index = 4 * cell_dofs[cells].reshape(-1, 1) + np.arange(4)
            if items:
                d_index = compat.cell_dofs(self.D)[cells].reshape(-1)
                dissipated += self.dissipation[0] * weight * self.dx(tag)
                self._d_index[tag] = d_index
            for item in items:
                if item.mu == 0.0:
                    continue
                q = fem.Function(self.Q, name=f"Cv_inv_{len(self.branches)}")
                q.x.array[:] = np.tile(IDENTITY, len(q.x.array) // 4)
                cv_inv = ufl.as_matrix([[q[0], q[1], 0], [q[1], q[2], 0], [0, 0, q[3]]])
                I1e = J ** (-2.0 / 3.0) * ufl.tr(C * cv_inv)
                mu = modulus * item.mu
                W_k = (constitutive.gent_energy(I1e, mu, G)
                       + constitutive.volumetric_energy(J, self.options.kappa * mu)) * weight * self.dx(tag)
                r_k = ufl.derivative(W_k, self.w, v)
                scale = fem.Constant(msh, PETSc.ScalarType(1.0))
                energy, residual = energy + W_k, residual + r_k
                tangent = tangent + scale * ufl.derivative(r_k, self.w, dw)
                self.branches.append(FemBranch(tag, mu, G, item.tau, q, cells, index, scale))
        self.total_energy = energy
        self.forms["residual"] = compat.form(residual)
        self.forms["tangent"] = compat.form(tangent)
        self.forms["energy"] = compat.form(energy)
        self.forms["dissipated"] = compat.form(dissipated if self.branches else 0 * weight * self.dx)

    # --- the viscous state ----------------------------------------------------------------------------------
    def viscous_state(self) -> list[np.ndarray]:
        """Each branch's C_v^-1 at its layer's owned points, (points, 4)."""
        return [b.q.x.array[b.index].copy() for b in self.branches]

    def set_viscous_state(self, state: list[np.ndarray]) -> None:
        for b, values in zip(self.branches, state):
            b.q.x.array[b.index] = values
            b.q.x.scatter_forward()

    def kinematics(self, cells: np.ndarray) -> np.ndarray:
        """(points, 5): F_rr, F_rz, F_zr, F_zz and the hoop stretch at the quadrature points of `cells`."""
        return compat.evaluate_expression(self._kinematics, self.msh, cells).reshape(-1, 5)

    def relax(self, old: list[np.ndarray], h: float) -> list[np.ndarray]:
        """Put into the branches the state after a step of h (s) from `old` at the current displacement (`relax`),
        and into `dissipation` the energy each point dissipated in it; returns the new state."""
        new, kin = [], {}
        self.dissipation.x.array[:] = 0.0
        for b, values in zip(self.branches, old):
            if b.tag not in kin:
                kin[b.tag] = self.kinematics(b.cells)
            state, flow = relax(kin[b.tag], values, h, b.tau, b.G)
            new.append(state)
            self.dissipation.x.array[self._d_index[b.tag]] += 2.0 * b.mu * b.tau / h * np.sum(flow**2, axis=1)
        self.dissipation.x.scatter_forward()
        self.set_viscous_state(new)
        return new

    def dissipated(self) -> float:
        """The energy dissipated in the last `relax`, in units of (4 pi/3) mu^d R_o^3 (as the radial history)."""
        return self.scalar("dissipated") / (4.0 * math.pi / 3.0)

    def set_algorithmic(self, h: float | None) -> None:
        """Scale each branch's share of the tangent by 1/(1 + h/tau_k), or back to 1 (the instantaneous tangent)."""
        for b in self.branches:
            b.scale.value = 1.0 if h is None else 1.0 / (1.0 + h / b.tau)
