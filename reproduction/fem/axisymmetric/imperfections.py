"""Imperfect meshes (Section 5.2): the reference section S_0 moved by delta A R_o times a critical mode.

The paper breaks the symmetry of the fundamental branch by moving the mesh nodes by a small multiple of the mode
of the linear analysis, X -> X + delta A u_c(X).  Three shapes u_c, all normalised to max |u_R| = 1 on the outer
surface (R_o = 1), so that delta A is the amplitude of the outer surface's radial displacement:

* "eigenvector": the finite-element critical mode, the SLEPc eigenvector of mode m of the tangent on the perfect
  fundamental branch at the impedance threshold (`postbuckling.critical_mode`), taken at the vertices;
* "impedance": the impedance method's mode shape at the threshold, u = U_r(r) P_m(cos theta) e_r +
  U_theta(r)/M dP_m/dtheta e_theta, evaluated at the radius r(R) each reference node has in the critical
  symmetric state (theta = Theta), signed so that U_r(r_o) > 0;
* "legendre": P_m(cos Theta) e_R, uniform through the wall.

The geometry of the mesh is affine (P1): moving its vertices is all there is; the model's reference cavity volume
is recomputed afterwards (`BalloonModel.refresh_reference`).

The 3D shell has no axis to take a Legendre mode about: `harmonic` moves its nodes (the curved cells' edge nodes
too) radially by a field of one spherical-harmonic degree, uniform through the wall, e.g. a random one
(`reproduction.studies.which_branch`).
"""

from __future__ import annotations

import numpy as np
from mpi4py import MPI

from reproduction.errors import InputError
from reproduction.fem import compat
from reproduction.physics import harmonics


def legendre(msh, m: int, amplitude: float) -> None:
    """Move the mesh nodes by amplitude P_m(cos Theta) e_R."""
    x = msh.geometry.x
    R = np.hypot(x[:, 0], x[:, 1])
    cos_theta = np.where(R > 0, x[:, 1] / np.where(R > 0, R, 1.0), 1.0)
    Pm = np.polynomial.legendre.legval(cos_theta, [0.0] * m + [1.0])
    x[:, 0] += amplitude * Pm * x[:, 0] / R
    x[:, 1] += amplitude * Pm * x[:, 1] / R


def impedance(msh, geometry, shape, state, amplitude: float) -> None:
    """Move the mesh nodes by amplitude times the impedance method's mode `shape` (`modes.ModeShape`) of the
    radially symmetric `state` (`radial.RadialState`) at the threshold."""
    x = msh.geometry.x
    R = np.hypot(x[:, 0], x[:, 1])
    theta = np.arctan2(x[:, 0], x[:, 1])
    r = state.current_radius(R)
    in_de = R <= geometry.R_m + 1e-12 if geometry.has_de_layer else np.zeros(R.shape, bool)
    u_r, u_t = np.zeros_like(R), np.zeros_like(R)
    for layer, mask in (("de", in_de), ("elastic", ~in_de)):
        if layer in shape.r and mask.any():
            # one theta per node: displacement() tabulates radii x angles, so interpolate node by node in r
            _, ur_grid, ut_grid = shape.displacement(layer, theta[mask])
            grid, columns = shape.r[layer], np.arange(mask.sum())
            u_r[mask] = [np.interp(rk, grid, ur_grid[:, j]) for rk, j in zip(r[mask], columns)]
            u_t[mask] = [np.interp(rk, grid, ut_grid[:, j]) for rk, j in zip(r[mask], columns)]
    outer = np.isclose(R, geometry.R_o, atol=1e-9)
    scale = msh.comm.allreduce(np.max(np.abs(u_r[outer])) if outer.any() else 0.0, op=MPI.MAX)
    sign = np.sign(shape.U_r["elastic" if "elastic" in shape.U_r else "de"][-1]) or 1.0
    u_r, u_t = sign * u_r / scale, sign * u_t / scale
    # e_r = (sin theta, cos theta), e_theta = (cos theta, -sin theta) in (X_1, X_2)
    x[:, 0] += amplitude * (u_r * np.sin(theta) + u_t * np.cos(theta))
    x[:, 1] += amplitude * (u_r * np.cos(theta) - u_t * np.sin(theta))


def perturb_mesh(model, values: np.ndarray, amplitude: float) -> None:
    """Move the mesh nodes by amplitude times the displacement part of `values` (owned W-values of the model,
    e.g. a SLEPc eigenvector), taken at the vertices."""
    import dolfinx.fem as fem
    from scipy.spatial import cKDTree


    w = fem.Function(model.W)
    w.x.array[: len(values)] = values
    w.x.scatter_forward()
    V1 = compat.function_space(model.msh, compat.vector_element(model.msh, 1))
    u1 = fem.Function(V1)
    u1.interpolate(w.sub(0).collapse() if model.has_potential else w)
    nodes = model.msh.geometry.x
    distance, index = cKDTree(V1.tabulate_dof_coordinates()[:, :2]).query(nodes[:, :2])
    if np.max(distance) > 1e-10:
        raise InputError("field imperfection: mesh vertices and P1 dofs do not coincide")
    nodes[:, :2] += amplitude * u1.x.array.reshape(-1, 2)[index]


def harmonic(msh, coefficients: np.ndarray, amplitude: float) -> None:
    """Move the nodes of a 3D mesh by amplitude f(X/|X|) X/|X|, f = sum_k c_k Y_lk of one degree l
    (`harmonics.field`, orthonormal Y_lk: the RMS of f over the sphere is |c|/sqrt(4 pi)).  Call the model's
    `refresh_reference` afterwards."""
    x = msh.geometry.x
    R = np.linalg.norm(x, axis=1)
    if np.any(R == 0):
        raise InputError("harmonic imperfection: a mesh node at the centre has no direction")
    direction = x / R[:, None]
    x += amplitude * harmonics.field(coefficients, direction)[:, None] * direction
