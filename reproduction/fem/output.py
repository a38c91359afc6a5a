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


def _fields(model):
    msh = model.msh
    P1v = compat.function_space(msh, compat.vector_element(msh, 1))
    P1 = compat.function_space(msh, compat.scalar_element(msh, 1))
    DG0 = compat.function_space(msh, compat.scalar_element(msh, 0, family="DG"))
    return P1v, P1, DG0


def write_states(model, path: str, states, modes=()) -> str:
    """Write [(name, W-values)] states (and [(name, W-values)] modes) to `path` (.xdmf). Returns the path."""
    msh, g = model.msh, model.geometry
    P1v, P1, DG0 = _fields(model)
    u_out = fem.Function(P1v, name="u")
    phi_out = fem.Function(P1, name="phi")
    layer = fem.Function(DG0, name="layer")
    layer.x.array[:] = 2.0
    layer.x.array[model.cell_tags.indices[model.cell_tags.values == DE]] = 1.0
    names = ("stretch_1", "stretch_2", "stretch_hoop")
    stretches = [fem.Function(DG0, name=n) for n in names]
    mode_out = fem.Function(P1v, name="mode")

    # principal stretches of the current state: in-plane eigenvalues of C_2D, and the hoop stretch x_1/X_1
    C2 = model._F2.T * model._F2
    tr = ufl.tr(C2)
    disc = ufl.sqrt(ufl.max_value((C2[0, 0] - C2[1, 1]) ** 2 + 4 * C2[0, 1] ** 2, 0.0))
    exprs = [compat.expression(ufl.sqrt((tr + disc) / 2), DG0), compat.expression(ufl.sqrt((tr - disc) / 2), DG0),
             compat.expression(model._hoop, DG0)]
    X = ufl.SpatialCoordinate(msh)
    R = ufl.sqrt(X[0] ** 2 + X[1] ** 2)
    phi_r = model.V * (ufl.min_value(R, g.R_m) - g.R_i) if model.has_potential else None
    phi_expr = None
    if model.has_potential:
        phi_expr = compat.expression(phi_r + ufl.split(model.w)[1], P1)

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
