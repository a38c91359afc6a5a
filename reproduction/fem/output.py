"""States as XDMF for ParaView: u, phi, the layer tags and the principal stretches.

XDMF in dolfinx 0.5 stores P1 fields only (no VTX: ADIOS2 is not built in), so the P2 displacement is
interpolated to P1; the stretches and the layer tag are cell-wise (DG0, at the cell midpoint).  Each state is
one time step (its index); eigenvectors ("modes") are written as displacement fields of their own.
"""

from __future__ import annotations

import ufl
from dolfinx import fem

from reproduction.fem import compat
from reproduction.fem.mesh import DE


def write_states(model, path: str, states, modes=()) -> str:
    """Write [(name, W-values)] states (and [(name, W-values)] modes) to `path` (.xdmf). Returns the path."""
    msh, g = model.msh, model.geometry
    P1v = compat.function_space(msh, compat.vector_element(msh, 1))
    P1 = compat.function_space(msh, compat.scalar_element(msh, 1))
    # principal stretches of the current state: in-plane (of C_2D) and the hoop stretch x_1/X_1 (the model's)
    DG0, stretch = model.stretch_expressions()
    u_out = fem.Function(P1v, name="u")
    phi_out = fem.Function(P1, name="phi")
    layer = fem.Function(DG0, name="layer")
    layer.x.array[:] = 2.0
    layer.x.array[model.cell_tags.indices[model.cell_tags.values == DE]] = 1.0
    names = ("stretch_1", "stretch_2", "stretch_hoop")
    stretches = [fem.Function(DG0, name=n) for n in names]
    exprs = [stretch["in_plane_max"], stretch["in_plane_min"], stretch["hoop"]]
    mode_out = fem.Function(P1v, name="mode")

    phi_expr = None
    if model.has_potential:  # phi = phi_r + phi_inh, phi_r = V̄ (R - R_i) in the DE layer
        X = ufl.SpatialCoordinate(msh)
        R = ufl.sqrt(X[0] ** 2 + X[1] ** 2)
        phi_expr = compat.expression(model.V * (ufl.min_value(R, g.R_m) - g.R_i) + ufl.split(model.w)[1], P1)

    saved = model.get_state()
    with compat.xdmf_file(model.comm, path) as f:
        f.write_mesh(msh)
        f.write_function(layer, 0.0)
        for t, (name, values) in enumerate(states):
            model.set_state(values)
            u_out.interpolate(model.w.sub(0) if model.has_potential else model.w)
            f.write_function(u_out, float(t))
            if phi_expr is not None:
                phi_out.interpolate(phi_expr)
                f.write_function(phi_out, float(t))
            for s, e in zip(stretches, exprs):
                s.interpolate(e)
                f.write_function(s, float(t))
        for t, (name, values) in enumerate(modes):
            model.set_state(values)
            mode_out.interpolate(model.w.sub(0) if model.has_potential else model.w)
            f.write_function(mode_out, float(t))
    model.set_state(saved)
    return path
