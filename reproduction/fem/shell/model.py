"""The whole electro-elastic bilayer shell in 3D: unknowns, energy, residual, tangent, rigid motions.

Unknowns on the shell B_0 = {R_i <= |X| <= R_o} (`mesh3d`, curved tetrahedra):
  u        continuous P2 displacement (u_1, u_2, u_3),
  phi_inh  continuous P1 potential, free only inside the DE layer (phi = phi_r + phi_inh, phi_inh = 0 on both
           electrodes and in the elastic layer); absent when the scene has no electric field,
  p_d, p_e (`pressure=True`, the default) a continuous P1 pressure in each layer (free in its closed layer,
           zero elsewhere, so that the pair is discontinuous across the interface as the hydrostatic stress is):
           the mixed (Taylor-Hood) form of the volume penalty.

Energy: the axisymmetric model's (`constitutive`), with the full F = I + Grad u and no weight:

    Pi = int_{B_0} W*(F, E_L) dX  -  P V_cav(u),   V_cav = -(1/3) int_{R=R_i} x . J F^-T N dS,

E_L = -(V̄ X/R + Grad phi_inh) in the DE layer.  With `pressure=True` the volume term K/2 (log J)^2 becomes
K_pw/2 (log J)^2 + p log J - p^2/(2 (K - K_pw)), which has the same stationary points (p = (K - K_pw) log J, the
sum K/2 (log J)^2) but imposes all but K_pw of the constraint weakly.  The quasi-incompressible K/mu = 10^3 needs
it with P2 tetrahedra a layer thick: the pure-displacement form locks (`benchmarks/bench_fem3d.py`, table
`mixed`, compares the degree-5 eigenvalues of the two forms; on the t^e = 0.9 bilayer it passes P̄ = -0.93 with no
crossing, the threshold being -0.79); the axisymmetric model, with four triangles through the wall, does not.
The pointwise share K_pw = POINTWISE_KAPPA mu (10 mu) is there because the continuous P1 pressure alone controls
only the P1 projection of log J: a volume change at the scale of the cells is free, and under a hydrostatic
pre-stress of order mu (p ~ P̄ at the inner face of the t^e = 0.9 bilayer near P̄ = -0.5) its geometric stiffness
p d^2(log J) makes it unstable.  Without K_pw the coarse bilayer has five spurious negative eigenvalues at
P̄ = -0.54 (down to -6.9), modes of the inner face of the DE layer a hundred times larger there than on the outer
surface, which neither the impedance method nor the axisymmetric model has; with K_pw = 10 mu none, and the
lowest eigenvalues keep the mixed form's values (degree 2: 6.505 against 6.50; the pure-displacement form 6.73,
its degree 3 24% stiffer) (docs/fem3d.md).
Residual and tangent are UFL derivatives of Pi: the tangent is symmetric.

Rigid motions.  W*, V_cav and the electric term are invariant under x -> Q x + c, so the three translations e_k
and, at an equilibrium, the three rotations e_k x x (x = X + u) are null vectors of the tangent (the pressure
potential is invariant, so these are exact).  Newton removes them by six pinned displacement components on the
outer surface, a statically determinate support (no reaction: the loads are self-equilibrated): at the
lowest node A (min X_3) all three, at the highest node B the two normal to AB, and at the node C of largest
X_1 the component along e_3 x (C - A).  The eigenproblem drops the pins and deflates the six null vectors
(`rigid_vectors`), as the axisymmetric model does with its one translation (docs/fem.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from reproduction.errors import InputError
from reproduction.fem import compat, constitutive
from reproduction.fem.axisymmetric.mesh import DE, ELASTIC, INNER, OUTER
from reproduction.fem.axisymmetric.model import LoadedModel
from reproduction.fem.shell.mesh import build_mesh3d, density3d
from reproduction.scene import Geometry, Material

#: the share K_pointwise/mu of the bulk modulus that the mixed form imposes at every point (the module docstring)
POINTWISE_KAPPA = 10.0


@dataclass(frozen=True)
class Model3DOptions:
    """K/mu, the mesh (a name of mesh3d.DENSITIES_3D or a Density3D), whether a potential exists, whether the
    volume penalty is mixed (a P1 pressure field), and the share of K/mu imposed at every point in the mixed
    form (default POINTWISE_KAPPA, at most half of K/mu)."""

    kappa: float = 1e3
    mesh: object = "coarse"
    electric: bool = True
    pressure: bool = True
    kappa_pointwise: float | None = None

    def __post_init__(self):
        if not (isinstance(self.kappa, (int, float)) and self.kappa > 0 and math.isfinite(self.kappa)):
            raise InputError(f"K/mu = {self.kappa} must be positive and finite")
        if self.kappa_pointwise is None:
            object.__setattr__(self, "kappa_pointwise", min(POINTWISE_KAPPA, self.kappa / 2) if self.pressure else 0.0)
        if not 0 <= self.kappa_pointwise < self.kappa:
            raise InputError(f"K_pointwise/mu = {self.kappa_pointwise}: the share of K/mu = {self.kappa} imposed at "
                             "every point must lie in [0, K/mu)")
        density3d(self.mesh)


class ShellModel(LoadedModel):
    """The discrete 3D problem: mesh, unknowns w = (u[, phi_inh][, p]), loads P̄, V̄ as Constants, compiled forms.

    The interface of the axisymmetric `BalloonModel` that `newton.NewtonSolver` and
    `newton.cavity_volume_constraint` use (forms, bcs, w, loads, state, cavity volume), plus the rigid motions
    and the outer-surface nodes that the 3D eigen-solver and the spherical-harmonic analysis read.
    """

    def __init__(self, geometry: Geometry, material: Material, options: Model3DOptions = Model3DOptions(),
                 comm=MPI.COMM_WORLD):
        super().__init__(geometry, material, options, comm, build_mesh3d(geometry, options.mesh, comm))
        msh = self.msh
        self.has_pressure = bool(options.pressure)

        # --- spaces: P2 displacement [x P1 potential] [x P1 pressure per layer] ---------------------------
        present = [tag for tag, there in ((DE, geometry.has_de_layer), (ELASTIC, geometry.has_elastic_layer)) if there]
        pressures = [f"p{tag}" for tag in present] if self.has_pressure else []  # "p1": DE, "p2": elastic
        names = ["u"] + (["phi"] if self.has_potential else []) + pressures
        elements = [compat.vector_element(msh, 2)] + [compat.scalar_element(msh, 1)] * (len(names) - 1)
        fields = self._unknowns(dict(zip(names, elements)))
        u, phi_inh = fields["u"], fields.get("phi")
        self.phi_inh = phi_inh  # the unknown part of the potential (phi = V̄ (R - R_i) + phi_inh), or None
        pressure = {tag: fields.get(f"p{tag}") for tag in (DE, ELASTIC)}

        # --- kinematics and energy: the shared constitutive law -----------------------------------------
        X = ufl.SpatialCoordinate(msh)
        F = ufl.Identity(3) + ufl.grad(u)
        self._F, self._u = F, u
        dx, ds = self.dx, self.ds
        g, mat, kappa, kp = geometry, material, options.kappa, options.kappa_pointwise
        energy = 0
        if g.has_de_layer:
            E_L = constitutive.radial_field(X, self.V) - ufl.grad(phi_inh) if self.has_potential else None
            energy += constitutive.layer_energy(F, 1.0, mat.Gd, kappa, E_L, pressure[DE], kp) * dx(DE)
        if g.has_elastic_layer:
            energy += constitutive.layer_energy(F, mat.mu_ratio, mat.Ge, kappa, p=pressure[ELASTIC],
                                                kappa_pointwise=kp) * dx(ELASTIC)
        N = ufl.FacetNormal(msh)
        cavity = constitutive.cavity_volume_density(F, X + u, N) * ds(INNER)
        self._compile(energy, cavity, u=[u[k] * dx for k in range(3)], volume=1.0 * dx)
        self._u_nodes()
        self._build_bcs()
        self.wall_volume = self.scalar("volume")
        self.refresh_reference()

    def refresh_reference(self) -> None:
        """Recompute the reference cavity volume and the nodes' actual reference coordinates (the rotations are
        about them); call it after moving the mesh nodes (an imperfection).  `node_X` keeps the nominal,
        perfect-sphere coordinates, which name the nodes by direction (the spherical harmonics, the surfaces)."""
        self.reference_cavity_volume = self.cavity_volume()
        self.node_X_actual = self._Uc.tabulate_dof_coordinates()[: len(self.node_X)]

    # --- the displacement nodes -----------------------------------------------------------------------
    def _u_nodes(self) -> None:
        """Reference coordinates (local nodes, owned first) and their three W-dofs; the outer and inner nodes."""
        Uc, to_W = self.displacement_space()
        imap = Uc.dofmap.index_map
        self._Uc = Uc
        self.node_X = Uc.tabulate_dof_coordinates()[: imap.size_local + imap.num_ghosts]
        self.node_dofs = to_W.reshape(-1, 3)
        self.n_owned_nodes = imap.size_local
        self.surface_nodes = {tag: np.asarray(fem.locate_dofs_topological(Uc, 2, self.facet_tags.find(tag)))
                              for tag in (INNER, OUTER)}

    def owned_surface_nodes(self, tag: int) -> np.ndarray:
        """Local indices of the owned displacement nodes of the INNER or OUTER surface (each once over the ranks)."""
        nodes = self.surface_nodes[tag]
        return nodes[nodes < self.n_owned_nodes]

    def displacement(self, values: np.ndarray | None = None) -> np.ndarray:
        """u at the local nodes (n, 3) for local W-values (default: the current state)."""
        values = self.w.x.array if values is None else values
        return values[self.node_dofs]

    # --- boundary conditions (homogeneous: they act on Newton increments) --------------------------------
    def _pin_nodes(self) -> list[tuple[np.ndarray, int]]:
        """[(local nodes, component)] of the six pins (A: 3 components, B: 2, C: 1; the module docstring)."""
        X = self.node_X[self.surface_nodes[OUTER]]
        comm = self.comm

        def extreme(key) -> np.ndarray:
            """The outer node maximising key(X) over all ranks (ties: the largest coordinates)."""
            best = max(((float(key(x)), tuple(x)) for x in X), default=(-np.inf, ()))
            return np.array(max(comm.allgather(best))[1])

        A = extreme(lambda x: -x[2])
        B = extreme(lambda x: x[2])
        C = extreme(lambda x: x[0])
        AB = (B - A) / np.linalg.norm(B - A)
        # the two directions normal to AB that are closest to e_1 and e_2 (AB is close to e_3 on a sphere)
        if not abs(AB[2]) > 0.9:
            raise InputError("3D mesh: the outer surface's lowest and highest nodes are not near the poles")
        at = lambda P: np.flatnonzero(np.all(np.isclose(self.node_X, P, rtol=0, atol=1e-12), axis=1))
        pins = [(at(A), k) for k in range(3)]
        pins += [(at(B), 0), (at(B), 1)]  # with A fixed, u_1 = u_2 = 0 at B stop the rotations about e_1, e_2
        if abs(C[0] - A[0]) < 1e-6:
            raise InputError("3D mesh: no outer node off the axis AB to stop the rotation about it")
        pins.append((at(C), 1))  # stops the rotation about e_3 (C - A has a large e_1 part)
        return pins

    def _build_bcs(self) -> None:
        zero = PETSc.ScalarType(0.0)
        ct = self.cell_tags
        self.bcs_free_rigid = []
        if self.has_potential:
            self.bcs_free_rigid.append(self._potential_bc(self.W.sub(self._field_index["phi"])))
        if self.has_pressure and self.geometry.has_de_layer and self.geometry.has_elastic_layer:
            # each layer's pressure lives on its closed layer: zero at the nodes the layer does not touch
            for tag in (DE, ELASTIC):
                Q = self.W.sub(self._field_index[f"p{tag}"])
                Qc, to_W = Q.collapse()
                everywhere = np.asarray(to_W)
                mine = fem.locate_dofs_topological(Q, 3, ct.find(tag))
                self.bcs_free_rigid.append(fem.dirichletbc(zero, np.setdiff1d(everywhere, mine).astype(np.int32), Q))
        by_component = {k: [] for k in range(3)}
        for nodes, k in self._pin_nodes():
            by_component[k].append(self.node_dofs[nodes, k])
        pins = [fem.dirichletbc(zero, np.unique(np.concatenate(d)).astype(np.int32), self.U.sub(k))
                for k, d in by_component.items()]
        # bcs: Newton's; bcs_free_rigid: the eigenproblem's (the rigid motions deflated instead)
        self.bcs = self.bcs_free_rigid + pins

    def surface_stretches(self, tag: int = INNER) -> tuple[float, float]:
        """(min, max) of |x - c|/|X| over the nodes of the INNER or OUTER surface (they lie on its sphere), c the
        mean translation: the pins let the balloon shrink towards one of them, which is no stretch."""
        nodes = self.owned_surface_nodes(tag)
        X = self.node_X[nodes]
        x = X + self.displacement()[nodes] - self.mean_translation()
        return self._min_max(np.linalg.norm(x, axis=1) / np.linalg.norm(X, axis=1))

    def inner_stretches(self) -> tuple[float, float]:
        return self.surface_stretches(INNER)

    # --- rigid motions ---------------------------------------------------------------------------------
    def remove_translation(self) -> None:
        """Shift u by the constant that makes its mean over the wall zero (int u dX = 0: the paper's last
        condition of eq. nonlin_sist in every direction), so that spherical harmonics of u_R refer to the centre."""
        self.w.x.array[self.node_dofs] -= self.mean_translation()
        self.w.x.scatter_forward()

    def mean_translation(self) -> np.ndarray:
        """The mean of u over the wall (the translation part of the state)."""
        return np.array([self.scalar_form(f) for f in self.forms["u"]]) / self.wall_volume

    def rigid_vectors(self) -> list[PETSc.Vec]:
        """The translations e_k and the rotations e_k x x (x = X + u, the current state) as W-vectors: the six
        null vectors of the tangent at an equilibrium without the pins."""
        x = self.node_X_actual + self.displacement()
        out = []
        for k in range(3):
            e = np.eye(3)[k]
            for field in (np.broadcast_to(e, x.shape), np.cross(e, x)):
                t = fem.Function(self.W)
                t.x.array[self.node_dofs] = field
                out.append(compat.petsc_vector(t).copy())
        return out
