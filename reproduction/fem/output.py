"""States as XDMF for ParaView: u, phi, the layer tags and, for the axisymmetric model, the principal stretches.

XDMF stores fields of the mesh's own degree only (dolfinx 0.5 has no VTX: ADIOS2 is not built in): the
axisymmetric mesh is linear, so its P2 displacement is interpolated to P1 (`degree=1`); the 3D mesh is
quadratic, so its displacement is written on its own nodes (`degree=2`).  phi = phi_r + phi_inh is interpolated
onto the same nodes; the stretches and the layer tag are cell-wise (DG0, at the cell midpoint).  Each state is
one time step (its index); eigenvectors ("modes") are written as displacement fields of their own.
"""

from __future__ import annotations

import ufl
from dolfinx import fem

from reproduction.fem import compat
from reproduction.fem.axisymmetric.mesh import DE


def write_states(model, path: str, states, modes=(), degree: int = 1) -> str:
    """Write [(name, W-values)] states (and [(name, W-values)] modes) of an axisymmetric (degree 1) or 3D
    (degree 2) model to `path` (.xdmf).  Returns the path."""
    msh, g = model.msh, model.geometry
    vectors = compat.function_space(msh, compat.vector_element(msh, degree))
    scalars = compat.function_space(msh, compat.scalar_element(msh, degree))
    DG0 = compat.function_space(msh, compat.scalar_element(msh, 0, "DG"))
    u_out, mode_out = fem.Function(vectors, name="u"), fem.Function(vectors, name="mode")
    phi_out, layer = fem.Function(scalars, name="phi"), fem.Function(DG0, name="layer")
    layer.x.array[:] = 2.0
    layer.x.array[model.cell_tags.indices[model.cell_tags.values == DE]] = 1.0
    stretches = []
    if hasattr(model, "stretch_expressions"):
        # principal stretches of the current state: in-plane (of C_2D) and the hoop stretch x_1/X_1 (the model's)
        DG0s, stretch = model.stretch_expressions()
        stretches = [(fem.Function(DG0s, name=f"stretch_{key}"), stretch[name])
                     for key, name in (("1", "in_plane_max"), ("2", "in_plane_min"), ("hoop", "hoop"))]
    phi_expr = None
    if model.phi_inh is not None:  # phi = phi_r + phi_inh, phi_r = V̄ (R - R_i) in the DE layer
        X = ufl.SpatialCoordinate(msh)
        R = ufl.sqrt(ufl.dot(X, X))
        phi_expr = compat.expression(model.V * (ufl.min_value(R, g.R_m) - g.R_i) + model.phi_inh, scalars)
    u = model.w.sub(0) if model.U is not model.W else model.w
    saved = model.get_state()
    with compat.xdmf_file(model.comm, path) as f:
        f.write_mesh(msh)
        f.write_function(layer, 0.0)
        for t, (_, values) in enumerate(states):
            model.set_state(values)
            u_out.interpolate(u)
            f.write_function(u_out, float(t))
            if phi_expr is not None:
                phi_out.interpolate(phi_expr)
                f.write_function(phi_out, float(t))
            for out, expr in stretches:
                out.interpolate(expr)
                f.write_function(out, float(t))
        for t, (_, values) in enumerate(modes):
            model.set_state(values)
            mode_out.interpolate(u)
            f.write_function(mode_out, float(t))
    model.set_state(saved)
    return path
