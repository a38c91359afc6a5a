"""Everything that depends on the dolfinx version, in one place.

Written against dolfinx 0.5.2 (Debian 12: ufl 2022.2, basix 0.5, ffcx 0.5, petsc4py 3.18).  Debian 13 ships
dolfinx 0.9, whose differences are all here: element constructors (`basix.ufl.element`,
`basix.ufl.mixed_element`), `fem.functionspace` (lower case), a Function's PETSc vector (`u.x.petsc_vec`),
the JIT keyword names (`jit_options`, `form_compiler_options`) and the lifting keyword (`alpha` for `scale`).
The rest of `reproduction.fem` calls only the functions below for those operations.
"""

from __future__ import annotations

import contextlib
import logging

import dolfinx
import dolfinx.fem.petsc
import ufl

from reproduction import log

VERSION = tuple(int(x) for x in dolfinx.__version__.split(".")[:2])
NEW_API = VERSION >= (0, 7)

# Form compilation: quadrature degrees are set per measure; these only tune the C compiler.  A process that finds
# another compiling the same form waits for it, here up to 300 s (dolfinx's 10 s is shorter than a 3D form takes).
_JIT = {"cffi_extra_compile_args": ["-O2"], "cffi_libraries": ["m"], "timeout": 300}


def vector_element(msh, degree: int):
    """Continuous Lagrange vector element of the given degree with gdim components."""
    if NEW_API:
        import basix.ufl
        return basix.ufl.element("Lagrange", msh.basix_cell(), degree, shape=(msh.geometry.dim,))
    return ufl.VectorElement("Lagrange", msh.ufl_cell(), degree)


def scalar_element(msh, degree: int, family: str = "Lagrange"):
    """Scalar element: continuous Lagrange by default, or e.g. family="DG" for cellwise constants."""
    if NEW_API:
        import basix.ufl
        return basix.ufl.element(family, msh.basix_cell(), degree)
    return ufl.FiniteElement(family, msh.ufl_cell(), degree)


def cell_vertices(msh):
    """Geometry node indices of each cell, shape (cells, nodes per cell)."""
    dofmap = msh.geometry.dofmap
    array = dofmap if NEW_API else dofmap.array
    return array.reshape(msh.topology.index_map(msh.topology.dim).size_local, -1)


def cell_dofs(V):
    """(Block) dof indices of each owned cell of the function space V, shape (cells, dofs per cell): the cell
    dofmap is an AdjacencyList in 0.5 (its `.array`) and an ndarray in 0.9."""
    cells = V.dofmap.list
    array = cells if NEW_API else cells.array
    topology = V.mesh.topology
    imap = topology.index_map(topology.dim)
    return array.reshape(imap.size_local + imap.num_ghosts, -1)[: imap.size_local]


def mixed_element(elements):
    if NEW_API:
        import basix.ufl
        return basix.ufl.mixed_element(list(elements))
    return ufl.MixedElement(list(elements))


def function_space(msh, element):
    with _compiling():  # the element's C code is compiled on its first use
        if NEW_API:
            return dolfinx.fem.functionspace(msh, element)
        return dolfinx.fem.FunctionSpace(msh, element)


def petsc_vector(u):
    """The PETSc Vec that shares memory with Function u."""
    return u.x.petsc_vec if NEW_API else u.vector


# The form compiler builds its C code with setuptools, which logs `running build_ext` and the gcc command lines on
# the root logger: those lines are dropped (shown under --verbose) and one progress line says what takes the time.
_COMPILING = {"active": False, "announced": False}


def _compiler_lines(record: logging.LogRecord) -> bool:
    if record.levelno >= logging.WARNING:
        return True
    if not _COMPILING["announced"] and (_COMPILING["active"] or "build_ext" in str(record.msg)):
        _COMPILING["announced"] = True
        log.progress("compiling the forms (first run on this machine; kept in the form cache for the next)")
    return log.verbose()


logging.getLogger().addFilter(_compiler_lines)


@contextlib.contextmanager
def _compiling():
    _COMPILING["active"] = True
    try:
        yield
    finally:
        _COMPILING["active"] = False


def form(ufl_form):
    """Compile a UFL form (residual, tangent, functional)."""
    with _compiling():
        if NEW_API:
            return dolfinx.fem.form(ufl_form, jit_options=_JIT)
        return dolfinx.fem.form(ufl_form, jit_params=_JIT)


def apply_lifting(b, a_forms, bcs, x0, scale: float) -> None:
    if NEW_API:
        dolfinx.fem.petsc.apply_lifting(b, a_forms, bcs=bcs, x0=x0, alpha=scale)
    else:
        dolfinx.fem.petsc.apply_lifting(b, a_forms, bcs=bcs, x0=x0, scale=scale)


def set_bc(b, bcs, x0=None, scale: float = 1.0) -> None:
    if NEW_API:
        dolfinx.fem.petsc.set_bc(b, bcs, x0=x0, alpha=scale)
    else:
        dolfinx.fem.petsc.set_bc(b, bcs, x0=x0, scale=scale)


def model_to_mesh(gmsh_model, comm, rank: int, gdim: int):
    """(mesh, cell_tags, facet_tags) from the gmsh model held by `rank`."""
    from dolfinx.io import gmshio
    out = gmshio.model_to_mesh(gmsh_model, comm, rank, gdim=gdim)
    msh = out[0]
    # Locating dofs on vertices, facets or cells needs entity-to-cell connectivity: 0.5 builds it lazily,
    # 0.9 requires it up front.
    tdim = msh.topology.dim
    for dim in range(tdim + 1):
        msh.topology.create_connectivity(dim, tdim)
    return msh, out[1], out[2]


def xdmf_file(comm, path: str):
    return dolfinx.io.XDMFFile(comm, path, "w")


def interpolation_points(V):
    """Reference points at which an Expression is evaluated to interpolate into V."""
    pts = V.element.interpolation_points
    return pts() if callable(pts) else pts


def expression(ufl_expr, V):
    with _compiling():
        return dolfinx.fem.Expression(ufl_expr, interpolation_points(V))


def quadrature_element(msh, degree: int, size: int):
    """A vector Quadrature element of `size` components at the default points of `degree` (quadrature-point
    state: a form using it must integrate with quadrature degree `degree`)."""
    if NEW_API:
        import basix.ufl
        return basix.ufl.quadrature_element(msh.basix_cell(), value_shape=(size,), scheme="default", degree=degree)
    return ufl.VectorElement("Quadrature", msh.ufl_cell(), degree, dim=size, quad_scheme="default")


def quadrature_points(msh, degree: int):
    """The reference points of the default quadrature rule of `degree` on the mesh's cell (those of
    `quadrature_element`)."""
    import basix
    cell = msh.basix_cell() if NEW_API else getattr(basix.CellType, msh.topology.cell_type.name)
    return basix.make_quadrature(cell, degree)[0]


def point_expression(ufl_expr, points):
    with _compiling():
        return dolfinx.fem.Expression(ufl_expr, points)


def evaluate_expression(expr, msh, cells):
    """Values of an Expression on `cells`, shape (cells, points x value size)."""
    return expr.eval(msh, cells) if NEW_API else expr.eval(cells)



def keep_ctrl_c(handler=None) -> None:
    """Put Python's SIGINT handler back where importing gmsh set SIGINT to the default (Ctrl-C would then kill
    the process without a word; with the handler it is a KeyboardInterrupt, which the command line reports).

    `handler`: the one to restore; by default the one gmsh found on its import (`gmsh.oldsig`), else Python's.
    Only the main thread handles signals: elsewhere nothing is done."""
    import signal
    import sys
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    if handler is None:
        handler = getattr(sys.modules.get("gmsh"), "oldsig", None)
        handler = signal.default_int_handler if handler is None else handler
    if signal.getsignal(signal.SIGINT) == signal.SIG_DFL:
        signal.signal(signal.SIGINT, handler)


def start_gmsh():
    """The gmsh module, initialised (the caller calls `gmsh.finalize()`), with Python's SIGINT handler kept.

    gmsh's module sets SIGINT to the default on import, before it loads its library (which takes a while: a
    Ctrl-C then would kill the process without a word, whichever thread the signal reaches), and newer versions
    in `initialize` too unless not `interruptible`.  Its import is given a `signal.signal` that leaves SIGINT as
    it is (gmsh keeps the handler it returns, Python's, to restore in `finalize`); `keep_ctrl_c` checks after."""
    import inspect
    import signal

    handler = signal.getsignal(signal.SIGINT)
    real = signal.signal

    def leave_sigint(signum, action):
        if signum == signal.SIGINT and action == signal.SIG_DFL:
            return signal.getsignal(signal.SIGINT)
        return real(signum, action)

    signal.signal = leave_sigint
    try:
        import gmsh
    finally:
        signal.signal = real
    keep_ctrl_c(handler)
    if "interruptible" in inspect.signature(gmsh.initialize).parameters:
        gmsh.initialize(interruptible=False)
    else:
        gmsh.initialize()
    keep_ctrl_c(handler)
    return gmsh


keep_ctrl_c()  # dolfinx 0.9 imports gmsh with dolfinx.io, above
