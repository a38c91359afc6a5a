"""The axisymmetric electro-elastic balloon (Section 5.1-5.2): unknowns, energy, residual and tangent.

Unknowns on the section S_0 (X_1 = rho >= 0 the distance from the axis, X_2 the axis):
  u        continuous P2 displacement (u_1, u_2),
  phi_inh  continuous P1 potential, free only inside the DE layer (phi = phi_r + phi_inh, phi_inh = 0 on both
           electrodes and in the elastic layer); absent when the scene has no electric field.

Energy (eq. nonlin_sist and the energy functional E of Section 5.1), with the axisymmetric deformation gradient
F = [[F_2D, 0], [0, x_1/X_1]] (hoop stretch r/R on the meridian plane is x_1/X_1) and the weight 2 pi rho:

    Pi = int_{S_0} W*(F, E_L) 2 pi rho dX  -  P V_cav(u),

    W*^d = -mu^d G^d/2 log(1 - (Ibar_1 - 3)/G^d) + K^d/2 (log J)^2 - eps J/2 E_L . C^-1 E_L,
    W*^e = -mu^e G^e/2 log(1 - (Ibar_1 - 3)/G^e) + K^e/2 (log J)^2,       Ibar_1 = J^(-2/3) I_1,

with K^s = kappa mu^s (kappa = K/mu, 10^3 by default), E_L = -Grad phi and phi_r = V(R - R_i)/(R_m - R_i)
= V̄ (R - R_i) in the DE layer (V = V̄ (R_m - R_i), eps = 1).  The follower pressure on the inner surface is
written as the potential -P V_cav of the cavity volume V_cav = -(1/3) int_{R=R_i} x . J F^-T N 2 pi rho dS
(N the outward normal of the solid): the inner surface is closed in 3D (it meets the axis at both poles),
so the pressure is conservative and dPi/du gives exactly the traction S^T N = -P J F^-T N of eq. nonlin_sist.
The residual and the tangent are UFL derivatives of Pi, so the tangent is symmetric.

The vertical rigid translation (eq. nonlin_sist, last line) is a null vector of the tangent: W*, the
cavity volume and the axis condition are all invariant under u_2 -> u_2 + c.  It is removed by pinning u_2 at
the outer south pole (one Dirichlet dof), and every converged state is shifted by the constant that makes
int rho u_2 dX = 0.  The pinned and the integral constraints select two complements of the same null vector,
so the equilibria coincide up to that shift and the tangent restricted to either complement is singular at
the same loads (see docs/fem.md); no Real space and no bordered row are needed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import dolfinx
import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from reproduction.errors import InputError
from reproduction.fem import compat, constitutive
from reproduction.fem.axisymmetric.mesh import AXIS, DE, ELASTIC, INNER, INTERFACE, OUTER, build_mesh, density
from reproduction.scene import Geometry, Material

CELL_QUADRATURE = 4  # degree 4 and 10 give the same lambda_i to 1e-7 (docs/fem.md)
FACET_QUADRATURE = 6  # integrates the cavity volume (a degree-5 polynomial on each facet) exactly


@dataclass(frozen=True)
class ModelOptions:
    """Numerical choices of the model: K/mu and the mesh density (a name of mesh.DENSITIES or a Density)."""

    kappa: float = 1e3
    mesh: object = "default"
    electric: bool = True  # potential unknowns when the geometry has a DE layer

    def __post_init__(self):
        if not (isinstance(self.kappa, (int, float)) and self.kappa > 0 and math.isfinite(self.kappa)):
            raise InputError(f"K/mu = {self.kappa} must be positive and finite")
        density(self.mesh)


class LoadedModel:
    """What the axisymmetric and the 3D model share: the mesh with its cell and facet tags, the quadrature measures
    `dx`, `ds`, the loads P̄ and V̄ as dolfinx Constants `P`, `V`, the unknowns (the state `w` in the space `W`, its
    displacement part `U`), the compiled forms `forms[name]` of the energy Pi = W* - P̄ V_cav and their assembled
    scalars (the cavity volume and its reference value, the energy) over the MPI communicator `comm`, the state as
    plain data (its owned entries) and the potential's boundary condition.

    A model's constructor calls `__init__` with its mesh, `_unknowns` with its elements, then `_compile` with its
    energy and cavity volume."""

    def __init__(self, geometry: Geometry, material: Material, options, comm, mesh) -> None:
        """`options`: the model's options (kappa, mesh, electric); `mesh`: (mesh, cell tags, facet tags)."""
        self.geometry, self.material, self.options, self.comm = geometry, material, options, comm
        self.msh, self.cell_tags, self.facet_tags = mesh
        self.has_potential = bool(options.electric and geometry.has_de_layer)
        self.P = fem.Constant(self.msh, PETSc.ScalarType(0.0))
        self.V = fem.Constant(self.msh, PETSc.ScalarType(0.0))
        self.dx = ufl.Measure("dx", domain=self.msh, subdomain_data=self.cell_tags,
                              metadata={"quadrature_degree": CELL_QUADRATURE})
        self.ds = ufl.Measure("ds", domain=self.msh, subdomain_data=self.facet_tags,
                              metadata={"quadrature_degree": FACET_QUADRATURE})

    def _unknowns(self, elements: dict) -> dict:
        """The space W of the fields' elements {name: element} (mixed if more than one; the first, "u", is the
        displacement), its displacement part U and the state w; returns {name: the UFL part of w}."""
        mixed = len(elements) > 1
        parts = list(elements.values())
        self.W = compat.function_space(self.msh, compat.mixed_element(parts) if mixed else parts[0])
        self.U = self.W.sub(0) if mixed else self.W
        self.w = fem.Function(self.W, name="state")
        self._field_index = {name: k for k, name in enumerate(elements)}
        return dict(zip(elements, ufl.split(self.w) if mixed else [self.w]))

    def field_dofs(self, name: str) -> np.ndarray:
        """Local W-dofs of the potential ("phi") or (3D) of the pressures of both layers ("p"); empty if absent."""
        keys = [k for n, k in self._field_index.items() if n == name or (name == "p" and n in ("p1", "p2"))]
        if not keys:
            return np.zeros(0, dtype=np.int64)
        return np.concatenate([np.asarray(self.W.sub(k).collapse()[1]) for k in keys])

    def _compile(self, energy, cavity, weight=None, **more) -> None:
        """The total energy Pi = energy - P̄ cavity and `forms`: its residual and symmetric tangent (UFL
        derivatives), the energy, the cavity volume and its gradient, the displacement-only mass (times `weight`:
        the metric of the eigenproblem K x = lambda M x) and the forms `more` (name: UFL form or list of them)."""
        self.cavity_volume_form = cavity
        self.total_energy = energy - self.P * cavity
        v, dw = ufl.TestFunction(self.W), ufl.TrialFunction(self.W)
        residual = ufl.derivative(self.total_energy, self.w, v)
        tangent = ufl.derivative(residual, self.w, dw)
        mixed = self.U is not self.W
        du = ufl.split(dw)[0] if mixed else dw
        dv = ufl.split(v)[0] if mixed else v
        mass = ufl.dot(du, dv) if weight is None else ufl.dot(du, dv) * weight
        self.forms = {
            "residual": compat.form(residual),
            "tangent": compat.form(tangent),
            "energy": compat.form(self.total_energy),
            "cavity": compat.form(cavity),
            "cavity_gradient": compat.form(ufl.derivative(cavity, self.w, v)),
            "mass": compat.form(mass * self.dx),
        }
        for name, form in more.items():
            self.forms[name] = [compat.form(f) for f in form] if isinstance(form, list) else compat.form(form)

    def _potential_bc(self, Q) -> fem.DirichletBC:
        """phi_inh = 0 on both electrodes (the inner surface and the interface, or the outer surface without an
        elastic layer) and in the elastic layer: only DE-interior values are free.  `Q`: the potential's subspace."""
        ft, tdim = self.facet_tags, self.msh.topology.dim
        electrode = INTERFACE if self.geometry.has_elastic_layer else OUTER
        fixed = [fem.locate_dofs_topological(Q, tdim - 1, np.concatenate([ft.find(INNER), ft.find(electrode)]))]
        if self.geometry.has_elastic_layer:
            fixed.append(fem.locate_dofs_topological(Q, tdim, self.cell_tags.find(ELASTIC)))
        return fem.dirichletbc(PETSc.ScalarType(0.0), np.unique(np.concatenate(fixed)), Q)

    def displacement_space(self) -> tuple:
        """(the displacement space collapsed, its local dofs' W-indices as an array)."""
        if self.U is self.W:
            return self.W, np.arange(self.n_local)
        Uc, to_W = self.U.collapse()
        return Uc, np.asarray(to_W)

    # --- loads ----------------------------------------------------------------------------------------
    def set_loads(self, P: float | None = None, V: float | None = None) -> None:
        if P is not None:
            self.P.value = float(P)
        if V is not None:
            if V != 0.0 and not self.has_potential:
                raise InputError("this model has no potential unknowns (no DE layer or electric=False): V̄ must be 0")
            self.V.value = float(V)

    @property
    def loads(self) -> dict:
        return {"P": float(self.P.value), "V": float(self.V.value)}

    # --- scalars ----------------------------------------------------------------------------------------
    def scalar(self, name: str) -> float:
        """The assembled scalar of `forms[name]`, summed over the ranks."""
        return self.scalar_form(self.forms[name])

    def scalar_form(self, form) -> float:
        """The assembled scalar of a compiled form, summed over the ranks."""
        return self.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def cavity_volume(self) -> float:
        return self.scalar("cavity")

    def mean_inner_stretch(self, volume: float | None = None) -> float:
        """(V_cav / V_cav(0))^(1/3): lambda_i on the spherical branch, a volume measure off it.

        Normalised by the discrete reference volume, so the polygonal inner boundary adds no bias.
        `volume`: the current cavity volume if already assembled."""
        volume = self.cavity_volume() if volume is None else volume
        return (volume / self.reference_cavity_volume) ** (1.0 / 3.0)

    def energy(self) -> float:
        return self.scalar("energy")

    def _min_max(self, values: np.ndarray) -> tuple[float, float]:
        """(min, max) of the ranks' local values over the communicator."""
        lo = self.comm.allreduce(values.min() if values.size else np.inf, op=MPI.MIN)
        hi = self.comm.allreduce(values.max() if values.size else -np.inf, op=MPI.MAX)
        return lo, hi

    # --- the unknowns: the mixed space W and the state w in it ----------------------------------------------
    @property
    def n_dofs(self) -> int:
        return self.W.dofmap.index_map.size_global * self.W.dofmap.index_map_bs

    @property
    def n_owned(self) -> int:
        return self.W.dofmap.index_map.size_local * self.W.dofmap.index_map_bs

    @property
    def n_local(self) -> int:
        imap = self.W.dofmap.index_map
        return (imap.size_local + imap.num_ghosts) * self.W.dofmap.index_map_bs

    # --- state as plain data (a branch stores these) -----------------------------------------------------
    def get_state(self) -> np.ndarray:
        """The owned entries of the state (ghosts follow from them)."""
        return self.w.x.array[: self.n_owned].copy()

    def set_state(self, values: np.ndarray) -> None:
        """Set the state from owned entries (or owned + ghost entries, whose ghosts are then refreshed)."""
        self.w.x.array[: self.n_owned] = values[: self.n_owned]
        self.w.x.scatter_forward()


class BalloonModel(LoadedModel):
    """The discrete problem: mesh, unknowns w = (u[, phi_inh]), loads P̄, V̄ as Constants, compiled forms.

    It knows nothing about paths or stability: `newton` solves it, `eigen` examines its tangent, `detect`
    (and the continuation) steps its loads.
    """

    def __init__(self, geometry: Geometry, material: Material, options: ModelOptions = ModelOptions(),
                 comm=MPI.COMM_WORLD):
        super().__init__(geometry, material, options, comm, build_mesh(geometry, options.mesh, comm))
        msh = self.msh

        # --- spaces: P2 displacement [x P1 potential] ---------------------------------------------
        potential = {"phi": compat.scalar_element(msh, 1)} if self.has_potential else {}
        fields = self._unknowns({"u": compat.vector_element(msh, 2), **potential})
        u, phi_inh = fields["u"], fields.get("phi")
        self.phi_inh = phi_inh  # the unknown part of the potential (phi = V̄ (R - R_i) + phi_inh), or None

        # --- kinematics: F = diag(F_2D, x_1/X_1), the shared constitutive law of `constitutive` -------------
        X = ufl.SpatialCoordinate(msh)
        rho = X[0]
        F2 = ufl.Identity(2) + ufl.grad(u)
        hoop = 1 + u[0] / rho  # x_1 / X_1
        F = constitutive.axisymmetric_gradient(F2, hoop)
        self._F2, self._hoop, self._u = F2, hoop, u
        self._true_field = None

        dx, ds = self.dx, self.ds
        weight = 2 * math.pi * rho
        g, mat, kappa = geometry, material, options.kappa

        energy = 0
        if g.has_de_layer:
            E_L = None
            if self.has_potential:
                E_L = constitutive.in_plane(constitutive.radial_field(X, self.V) - ufl.grad(phi_inh))
                self._true_field = ufl.inv(F).T * E_L  # e = F^-T E_L (post-processing: `cell_stretches`)
            energy += constitutive.layer_energy(F, 1.0, mat.Gd, kappa, E_L) * weight * dx(DE)
        if g.has_elastic_layer:
            energy += constitutive.layer_energy(F, mat.mu_ratio, mat.Ge, kappa) * weight * dx(ELASTIC)

        # The cavity volume, revolved: the inner surface meets the axis at both poles, so it is closed.
        N = ufl.FacetNormal(msh)
        cavity = constitutive.cavity_volume_density(F, constitutive.in_plane(X + u), constitutive.in_plane(N))
        cavity = cavity * weight * ds(INNER)
        self._compile(energy, cavity, weight, rho_u2=rho * u[1] * dx, rho=rho * dx)
        self._stretch_expressions = None  # compiled on first use (post-processing only)
        self._build_bcs()
        self._u2_dofs = np.asarray(self.U.sub(1).collapse()[1])
        # The surface tables keep the nodes' nominal (perfect-sphere) coordinates, which identify them by radius
        # and angle even after an imperfection moved the mesh.
        self._outer = self._surface_dofs(OUTER)
        self._inner = self._surface_dofs(INNER)
        self.refresh_reference()

    def refresh_reference(self) -> None:
        """Recompute the reference cavity volume; call it after moving the mesh nodes (an imperfection,
        Section 5.2)."""
        self.reference_cavity_volume = self.cavity_volume()

    def surface_dofs(self, tag):
        """(nominal coordinates, dofs of u_1, dofs of u_2) of the owned nodes of the OUTER or INNER surface."""
        return {OUTER: self._outer, INNER: self._inner}[tag]

    # --- boundary conditions (all homogeneous: they act on Newton increments and eigenvectors) -----
    def _build_bcs(self):
        msh, ft, fdim = self.msh, self.facet_tags, 1
        msh.topology.create_connectivity(fdim, 2)
        msh.topology.create_connectivity(0, 2)
        zero = PETSc.ScalarType(0.0)
        axis_dofs = fem.locate_dofs_topological(self.U.sub(0), fdim, ft.find(AXIS))
        R_o = self.geometry.R_o
        pole = dolfinx.mesh.locate_entities(msh, 0, lambda x: np.isclose(x[0], 0.0) & np.isclose(x[1], -R_o))
        pin_dofs = fem.locate_dofs_topological(self.U.sub(1), 0, pole)
        pin = fem.dirichletbc(zero, pin_dofs, self.U.sub(1))
        # bcs: what Newton uses; bcs_free_translation: the same without the pin (the eigenproblem deflates the
        # translation instead, see eigen.py)
        self.bcs_free_translation = [fem.dirichletbc(zero, axis_dofs, self.U.sub(0))]
        if self.has_potential:
            self.bcs_free_translation.append(self._potential_bc(self.W.sub(1)))
        self.bcs = self.bcs_free_translation + [pin]

    def _surface_dofs(self, tag):
        """Owned dofs (in W) of u_1, u_2 at the nodes of a tagged surface, and their reference coordinates."""
        Uc, to_W = self.displacement_space()
        dofs = fem.locate_dofs_topological(Uc, 1, self.facet_tags.find(tag))  # blocked (node) indices
        coords = Uc.tabulate_dof_coordinates()[dofs, :2]
        bs = Uc.dofmap.index_map_bs
        d1, d2 = to_W[bs * dofs], to_W[bs * dofs + 1]
        owned = d1 < self.n_owned  # each node once over the ranks
        return coords[owned], d1[owned], d2[owned]

    def surface_vertices(self, tag) -> tuple[np.ndarray, np.ndarray]:
        """(nominal X, current x) of the owned mesh vertices of the OUTER or INNER surface (which lie on its
        nominal radius; the P2 edge midpoints lie inside the arc and are left out), for the current state."""
        coords, d1, d2 = self.surface_dofs(tag)
        radius = self.geometry.R_o if tag == OUTER else self.geometry.R_i
        on = np.isclose(np.hypot(coords[:, 0], coords[:, 1]), radius, rtol=0, atol=1e-9)
        a = self.w.x.array
        return coords[on], coords[on] + np.column_stack([a[d1[on]], a[d2[on]]])

    def inner_stretches(self) -> tuple[float, float]:
        """(min, max) of |x|/|X| over the mesh vertices of the inner surface (they lie on R = R_i)."""
        X, x = self.surface_vertices(INNER)
        return self._min_max(np.hypot(x[:, 0], x[:, 1]) / np.hypot(X[:, 0], X[:, 1]))

    # --- the rigid translation ------------------------------------------------------------------------
    def translation_shift(self) -> float:
        """c such that int rho (u_2 - c) dX = 0 for the current state."""
        return self.scalar("rho_u2") / self.scalar("rho")

    def remove_translation(self) -> None:
        """Shift u_2 by a constant (a null vector) so that the state satisfies int rho u_2 dX = 0."""
        self.w.x.array[self._u2_dofs] -= self.translation_shift()
        self.w.x.scatter_forward()

    def translation_vector(self) -> PETSc.Vec:
        """The rigid vertical translation u = e_2 (a null vector of the tangent without the pin)."""
        t = fem.Function(self.W)
        t.x.array[self._u2_dofs] = 1.0
        return compat.petsc_vector(t).copy()

    # --- post-processing ---------------------------------------------------------------------------------
    def radial_profile(self, values: np.ndarray, surface: int = OUTER) -> tuple[np.ndarray, np.ndarray]:
        """(Theta, u_R) on the outer (OUTER) or the inner (INNER) surface for local W-values (a state or an
        eigenvector), on every rank.

        Theta is the reference polar angle from the north pole, u_R = u . e_R (the reference radial direction,
        which is the current one on the fundamental branch).
        """
        coords, d1, d2 = self._outer if surface == OUTER else self._inner
        R = np.hypot(coords[:, 0], coords[:, 1])
        uR = (values[d1] * coords[:, 0] + values[d2] * coords[:, 1]) / R
        theta = np.arctan2(coords[:, 0], coords[:, 1])
        theta = np.concatenate(self.comm.allgather(theta))
        uR = np.concatenate(self.comm.allgather(uR))
        theta, idx = np.unique(theta, return_index=True)
        return theta, uR[idx]

    def outer_radii(self) -> tuple[float, float]:
        """(min, max) of the current distance |x| from the centre over the outer surface."""
        coords, d1, d2 = self._outer
        a = self.w.x.array
        return self._min_max(np.hypot(coords[:, 0] + a[d1], coords[:, 1] + a[d2]))

    def amplitude(self) -> float:
        """A = (max |u| - min |u|)/R_o over the outer surface (Section 5.3, without the sign of delta A)."""
        coords, d1, d2 = self._outer
        a = self.w.x.array
        lo, hi = self._min_max(np.hypot(a[d1], a[d2]))
        return (hi - lo) / self.geometry.R_o

    def stretch_expressions(self):
        """(DG0 space, {name: Expression}) of the current state's principal stretches at the cell midpoints:
        "in_plane_min", "in_plane_max" (square roots of the eigenvalues of C_2D), "hoop" (x_1/X_1), the reference
        midpoint "X1", "X2" and, with a potential, "field": the magnitude of the true electric field F^-T E_L (in
        the DE layer; the elastic layer carries none).  Compiled on first use (post-processing only)."""
        if self._stretch_expressions is None:
            space = compat.function_space(self.msh, compat.scalar_element(self.msh, 0, "DG"))
            C2 = self._F2.T * self._F2
            half_trace, det = ufl.tr(C2) / 2, ufl.det(C2)
            root = ufl.sqrt(ufl.max_value(half_trace**2 - det, 0.0))
            X = ufl.SpatialCoordinate(self.msh)
            exprs = {"in_plane_min": ufl.sqrt(half_trace - root), "in_plane_max": ufl.sqrt(half_trace + root),
                     "hoop": self._hoop, "X1": X[0], "X2": X[1]}
            if self._true_field is not None:
                exprs["field"] = ufl.sqrt(ufl.dot(self._true_field, self._true_field))
            self._stretch_expressions = (space, {k: compat.expression(e, space) for k, e in exprs.items()})
        return self._stretch_expressions

    def cell_stretches(self) -> dict:
        """Per cell (owned, at its midpoint) of the current state: the reference midpoint X (n, 2), the smallest
        and largest principal stretch in the meridian plane, the hoop stretch x_1/X_1 and, with a potential, the
        true field (`stretch_expressions`).  Where the wall is most compressed is where a surface instability
        starts."""
        space, exprs = self.stretch_expressions()
        n = space.dofmap.index_map.size_local  # owned cells (DG0: one dof each, owned first)
        values = {}
        for name, e in exprs.items():
            f = fem.Function(space)
            f.interpolate(e)
            values[name] = f.x.array[:n].copy()
        out = {"X": np.column_stack([values.pop("X1"), values.pop("X2")])}
        return {**out, **values}
