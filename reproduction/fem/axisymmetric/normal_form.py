"""Koiter's normal form of a simple bifurcation of the finite-element model, from the derivatives of its energy.

At a bifurcation (x_c, p_c) of the fundamental branch w_0(p), p the stepped load (P̄ or V̄), the tangent K = Π''
has the null vector phi (`eigen.EigenSolver`, normalised to max |u_R| = 1 on the outer surface, signed so that its
Legendre c_m > 0, as the imperfections of Section 5.3 are).  On w = w_0(p) + a phi + a^2 v_2 + ... the total
energy Π = E - P̄ V_cav of `model.total_energy` reduces to (docs/postbuckling.md, "Normal forms")

    Π_red(a, p) = c2 (p - p_c) a^2/2 + a3 a^3/6 + b4 a^4/24,

    a3 = D3Π[phi, phi, phi],
    b4 = D4Π[phi, phi, phi, phi] - 3 g^T K^+ g,          g = D3Π[phi, phi, .],
    c2 = d(phi^T K phi)/dp along w_0 = D3Π[phi, phi, w_0'] + dD2Π[phi, phi]/dp at fixed w,   K w_0' = -dR/dp,

DkΠ the k-th derivative of Π in w, K^+ the inverse of K on the complement of phi and of the rigid translation.
Its equilibria dΠ_red/da = 0 are the bifurcated branch: p - p_c = -a3/(2 c2) a (transcritical) or, when a3
vanishes, -b4/(6 c2) a^2 (a pitchfork).  The energy is a UFL form: its third and fourth derivatives along phi are
assembled scalars, g an assembled vector, the two solves use the Newton factorisation of K at the critical state,
and dD2Π/dp is a central difference, exact because Π is linear in P̄ and quadratic in V̄.  For an odd mode the
mirror symmetry of the mesh makes a3 vanish: its cells' contributions cancel, to the accuracy of phi and of the
state (`a3_cells`, the sum of their magnitudes, is the scale); `bifurcation_kind` calls the point transcritical
only where the cubic term outweighs the quartic one at amplitudes above `AMPLITUDE_RESOLUTION` and a3 is not
such a cancellation (`CANCELLATION`), and a pitchfork subcritical when its
branch bends back to the loads the path has passed.  Along a path that steps a charge, a gas amount or a volume
(`controlled.ControlledProblem`) the same coefficients come from the bordered system of the control
(`koiter`; docs/incremental.md §10), and p is the control's parameter.
"""

from __future__ import annotations

import dolfinx.fem.petsc
import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from reproduction.fem import compat
from reproduction.fem.axisymmetric.mesh import OUTER
from reproduction.fem.newton import NewtonSolver

#: Below this amplitude (in R_o; phi has max |u_R| = 1) a cubic term is not resolved: a bifurcation whose cubic
#: term matters only below it is a pitchfork (a tenth of the paper's imperfection delta A = 1e-5).
AMPLITUDE_RESOLUTION = 1e-6
#: a3 is zero where it is less than this share of the sum of its cells' magnitudes: for an odd mode the halves of the
#: mirror-symmetric mesh cancel to the accuracy of phi and of the state (measured 1e-11 to 5.5e-6 of that sum, coarse
#: mesh, the Newton and the bordered solves, two BLAS libraries), for the even m = 4 near miss of
#: t^e = 0.9 not at all (0.51)
CANCELLATION = 1e-3
BIFURCATION_KINDS = ("transcritical", "pitchfork-subcritical", "pitchfork-supercritical")


class NormalForm:
    """The forms of the derivatives of the model's energy along a direction phi (compiled once per model)."""

    def __init__(self, model):
        self.model = model
        w, W = model.w, model.W
        self.phi = fem.Function(W, name="phi")
        v = ufl.TestFunction(W)
        d1 = ufl.derivative(model.total_energy, w, self.phi)
        d2 = ufl.derivative(d1, w, self.phi)
        d3 = ufl.derivative(d2, w, self.phi)
        d4 = ufl.derivative(d3, w, self.phi)
        # D3Π[phi, phi, phi] cell by cell (a DG0 test function on each integrand): a3 is their sum, and their
        # magnitudes tell how much it is a cancellation
        cell = ufl.TestFunction(compat.function_space(model.msh, compat.scalar_element(model.msh, 0, "DG")))
        d3_cells = ufl.Form([part.reconstruct(integrand=part.integrand() * cell) for part in d3.integrals()])
        self.forms = {"d2": compat.form(d2), "d3_cells": compat.form(d3_cells), "d4": compat.form(d4),
                      "g": compat.form(ufl.derivative(d2, w, v))}

    def scalar(self, name: str) -> float:
        return self.model.comm.allreduce(fem.assemble_scalar(self.forms[name]), op=MPI.SUM)

    def cubic(self) -> tuple[float, float]:
        """(a3 = D3Π[phi, phi, phi], the sum over the cells of the magnitude of each one's part of it): the second
        is the scale against which a3 is zero (for an odd mode the two halves of the mirror-symmetric mesh cancel,
        to the accuracy of phi and of the state)."""
        cells = NewtonSolver.assemble_vector(self.forms["d3_cells"],
                                             dolfinx.fem.petsc.create_vector(self.forms["d3_cells"]))
        parts = cells.getArray()  # owned cells: each rank sums its own
        local = (float(np.sum(parts)), float(np.sum(np.abs(parts))))
        cells.destroy()
        return tuple(self.model.comm.allreduce(v, op=MPI.SUM) for v in local)

    def vector(self, name: str, out) -> np.ndarray:
        """The assembled linear form with the entries of the constrained dofs zeroed (the axis, the potential's
        Dirichlet dofs; not the pin, which is no constraint: the form stays orthogonal to the translation), as
        owned entries."""
        NewtonSolver.assemble_vector(self.forms[name], out)
        compat.set_bc(out, self.model.bcs_free_translation)
        return out.getArray()[: self.model.n_owned].copy()


def koiter(problem, x: np.ndarray, p: float, phi: np.ndarray, direction: float,
           forms: NormalForm | None = None) -> dict:
    """The normal form at the bifurcation (x, p) of the fundamental branch of `problem`, phi its null vector (owned
    entries, as `EigenSolver` gives it), `direction` the sign of dp along the path there.

    `problem` is a `problem.BalloonProblem` (p its load, P̄ or V̄) or a
    `controlled.ControlledProblem` (p the charge, gas amount or volume; x carries the freed load s).  Under
    a control the second-order correction and the path's tangent solve the bordered system [[K, b], [a^T, c]] of
    the control's equation (docs/incremental.md §10): (v_2, s_2) from the right-hand side -(g, r G)/2, with
    G = d(D2Π[phi, phi])/ds at fixed w and r the row's scale (`ControlledProblem.row_scale`); then
    b4 = D4Π + 6 (v_2 . g + s_2 G) and c2 = g . w' + G s' + H along the controlled tangent (w', s'), H = 0 but
    where the control is held and p is a load stepped against it (then H = d(D2Π[phi, phi])/dp at fixed w and s).
    Without a control s is p, s_2 = 0, s' = 1 and H = 0: the formulas of the module docstring.

    Returns plain data: a3, a3_cells (the sum of the magnitudes of a3's cell contributions), b4, c2
    (c2 / phi^T M phi is the eigenvalue's dmu/dp), the checks phi^T K phi /
    phi^T M phi (the eigenvalue, ~0) and |K v_2 + b s_2 + g/2| / |g| (~0), the predicted branch slope dp/da
    (transcritical) or curvature d2p/da2 (pitchfork) per unit of phi's amplitude a and per unit of the paper's A
    (A = a (max phi_R - min phi_R) on the outer surface for small a), and `bifurcation_kind`."""
    controlled = hasattr(problem, "control")
    base = problem.base if controlled else problem
    w, s = problem.split(x) if controlled else (x, p)
    if controlled:
        problem.load(x, p)  # the stepped load too, where the control is held
    model, comm = base.model, base.model.comm
    forms = forms or NormalForm(model)
    dot = lambda a, b: comm.allreduce(float(np.dot(a, b)), op=MPI.SUM)
    phi = np.asarray(phi[: model.n_owned], dtype=float)
    solve = base.jacobian(w, s)  # K at the critical state, factorised (pinned: see `problem`)
    forms.phi.x.array[: model.n_owned] = phi
    forms.phi.x.scatter_forward()
    Mphi = base._mass_block(phi[:, None])[:, 0]
    phi_M_phi = dot(phi, Mphi)
    translation = base._translation
    Mt = base._mass_block(translation[:, None])[:, 0]
    fixed = base._fixed_dofs()

    def complement(y: np.ndarray) -> np.ndarray:
        """y M-orthogonal to phi and to the translation (where K^+ acts)."""
        y = y - phi * dot(Mphi, y) / phi_M_phi
        return y - translation * dot(Mt, y) / dot(Mt, translation)

    def free(f: np.ndarray) -> np.ndarray:
        """A force orthogonal to phi, zero at the Dirichlet dofs: with f orthogonal to the translation the pinned
        system then solves K y = f (`problem.BalloonProblem.stability`)."""
        f = f - Mphi * dot(phi, f) / phi_M_phi
        f[fixed] = 0.0
        return f

    def inverse(f: np.ndarray) -> np.ndarray:
        """K^+ f for a force f orthogonal to the translation."""
        return complement(solve([free(f)])[0])

    (a3, a3_cells), d2, d4 = forms.cubic(), forms.scalar("d2"), forms.scalar("d4")  # at (w, s): `jacobian` loaded it
    g = forms.vector("g", base._rhs.duplicate())

    def load_derivative(view, value: float) -> float:
        """d(D2Π[phi, phi])/d(the load of `view`) at fixed w: a central difference, exact since Π is linear in
        P̄ and quadratic in V̄."""
        h = 0.125
        view.load(w, value + h)
        up = forms.scalar("d2")
        view.load(w, value - h)
        down = forms.scalar("d2")
        view.load(w, value)
        return (up - down) / (2 * h)

    G = load_derivative(base, s)
    # holding a control, p is a load of Π too (P̄ at a held charge, V̄ at a held gas amount)
    H = load_derivative(problem.stepper, p) if controlled and problem.stepper is not None else 0.0
    if controlled:
        b, a, c = problem._border()
        z_b = inverse(b)
        schur = c - dot(a, z_b)

        def bordered(f: np.ndarray, f_s: float) -> tuple[np.ndarray, float]:
            z = inverse(f)
            y_s = (f_s - dot(a, z)) / schur
            return z - z_b * y_s, y_s

        v2, s2 = bordered(-0.5 * g, -0.5 * problem.row_scale() * G)
        dF_w, dF_s = problem.split(problem.dF_dp(x, p))
        w1, s1 = bordered(-dF_w, -dF_s)
    else:
        b, v2, s2 = 0.0, -0.5 * inverse(g), 0.0
        w1, s1 = inverse(-base.dF_dp(w, s)), 1.0  # the fundamental branch's dw/dp
    b4 = d4 + 6.0 * (dot(v2, g) + s2 * G)
    c2 = dot(g, w1) + G * s1 + H
    # K v_2 = -g/2 - b s_2 on the complement: K_pinned acts as K on v_2 shifted to a zero pinned entry, off the pin
    Kv2 = base._matrix_block(base.newton.A, (v2 - translation * base._pin_values(v2[:, None])[0])[:, None])[:, 0]
    r, g_free = free(Kv2 + b * s2) + 0.5 * free(g), free(g)
    _, uR = model.radial_profile(phi, OUTER)
    spread = float(np.max(uR) - np.min(uR))
    out = {"a3": a3, "a3_cells": a3_cells, "b4": b4, "c2": c2, "eigenvalue": d2 / phi_M_phi, "phi_M_phi": phi_M_phi,
           "second_order_residual": float(np.sqrt(dot(r, r) / dot(g_free, g_free))),
           "amplitude_per_a": spread, "kind": bifurcation_kind(a3, b4, c2, direction, a3_cells)}
    if out["kind"] == "transcritical":
        out["slope_dp_da"] = -a3 / (2.0 * c2)
        out["slope_dp_dA"] = out["slope_dp_da"] / spread
    else:
        out["curvature_d2p_da2"] = -b4 / (3.0 * c2)
        out["curvature_d2p_dA2"] = out["curvature_d2p_da2"] / spread**2
    return out


def bifurcation_kind(a3: float, b4: float, c2: float, direction: float, a3_cells: float = 0.0) -> str:
    """transcritical where the cubic term outweighs the quartic one above AMPLITUDE_RESOLUTION (the two balance at
    a = 3 |a3/b4|) and a3 is not a cancellation (more than CANCELLATION of `a3_cells`, the sum of its cells'
    magnitudes), else a pitchfork: subcritical if its branch p - p_c = -b4 a^2/(6 c2) lies on the side of the
    loads the path has already passed (against `direction`, the sign of dp along the path)."""
    if abs(3.0 * a3) > AMPLITUDE_RESOLUTION * abs(b4) and abs(a3) > CANCELLATION * a3_cells:
        return "transcritical"
    return "pitchfork-subcritical" if -b4 / c2 * direction < 0 else "pitchfork-supercritical"
