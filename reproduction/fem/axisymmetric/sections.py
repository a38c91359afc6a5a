"""Deformed sections for plotting: the meridian section of a state as plain arrays (Figs. 10, 11, 13)."""

from __future__ import annotations

import numpy as np

from reproduction.errors import InputError
from reproduction.fem import compat


def deformed_section(problem, x: np.ndarray) -> dict:
    """The section at state x (serial): reference vertices X (n, 2), the displacement u (n, 2) at them, the
    triangles (k, 3) and the layer tag of each triangle (mesh.DE or mesh.ELASTIC).  The state is shifted so that
    int rho u_2 dX = 0 (the section centred on the origin); the problem is left at x."""
    import dolfinx.fem as fem


    model = problem.model
    if model.comm.size != 1:
        raise InputError("deformed_section: plotting runs on one process")
    problem.load(x, problem.p)
    model.remove_translation()
    V1 = compat.function_space(model.msh, compat.vector_element(model.msh, 1))
    u1 = fem.Function(V1)
    u1.interpolate(model.w.sub(0).collapse() if model.has_potential else model.w)
    triangles = compat.cell_dofs(V1)
    layer = np.zeros(triangles.shape[0], dtype=int)
    layer[model.cell_tags.indices] = model.cell_tags.values
    section = {"X": V1.tabulate_dof_coordinates()[:, :2], "u": u1.x.array.reshape(-1, 2).copy(),
               "triangles": np.asarray(triangles), "layer": layer}
    problem.load(x, problem.p)
    return section
