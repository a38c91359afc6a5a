"""Design by root-finding: the boundary value of one scene parameter at which an instability is just suppressed,
with the sensitivities of the boundary to every other parameter (Section 4.2.3, Fig. 7: the critical coating).

The instabilities (`DESIGN_KINDS`), read on the scene's loading path:

* necking: the bifurcation m = 1 in extension (the voltage-controlled path, or the extension side of a pressure-
  controlled one; Figs. 5-7);
* wrinkling: the scene's modes m >= 2 in extension (the short-wave surface modes of coated balloons under
  voltage, docs/incremental.md "Beyond the paper");
* buckling: the scene's modes in compression (pressure control, P̄ < 0; Figs. 3-4, 8).

The operating point is the scene's value of the load stepped along the path (P̄ under pressure control, V̄ under
voltage control).  With an operating load the instability is suppressed when its first bifurcation comes after
that load; the boundary solves g_m(λ_i; p) = 0 together with L(λ_i; p) = L_op (L the control load; the "load"
system of `reproduction.boundaries.trace`).  Without one (the load is 0) it is suppressed when the kind does not
bifurcate on the path at all; the boundary is then where its last pair of roots meets and vanishes, g_m = ∂g_m/∂λ_i = 0
(the "turn" system: Fig. 7's t^e_c, where the necking interval closes).

The boundary is bracketed by fresh searches stepping away from the scene's value, narrowed by bisection and
solved by Newton's method on the augmented system.  The sensitivities are those of the boundary (its value v and
its critical stretch λ_i) to every other scene parameter q, from the implicit function theorem on the same
system: d(v, λ_i)/dq = -F_x⁻¹ F_q (`trace.implicit_derivatives`).
"""

from __future__ import annotations

import math

import numpy as np

from reproduction.boundaries import trace
from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import stability
from reproduction.scene import DESIGN_KINDS, Scene

#: Parameters a design may vary.
VARIED = ("te", "td", "mu_ratio")
#: First step away from the scene's value when bracketing (in the parameter's coordinate: ln for μ^e/μ^d), the
#: growth of the steps, and their number.
FIRST_STEP = 0.005
STEP_GROWTH = 2.0
MAX_STEPS = 14
#: The bisection narrows the bracket to this (coordinate) width before Newton's method.
NARROW = 2e-4


def kind_of(scene: Scene, suppress: str) -> tuple[str, tuple[int, ...]]:
    """(side, modes) of the instability `suppress` on the scene's path."""
    if suppress not in DESIGN_KINDS:
        raise InputError(f"unknown instability {suppress!r}: expected one of {', '.join(DESIGN_KINDS)}")
    modes = scene.stability.all_modes
    if suppress == "necking":
        return "extension", (1,)
    if suppress == "wrinkling":
        wrinkles = tuple(m for m in modes if m >= 2)
        if not wrinkles:
            raise InputError("wrinkling is a mode m >= 2: the scene's modes have none")
        return "extension", wrinkles
    if scene.loading.control == "V":
        raise InputError("buckling needs compression, and a voltage-controlled path only inflates: load by the "
                         "pressure at a fixed voltage (--V)")
    return "compression", modes


def operating_load(scene: Scene) -> float | None:
    """The scene's value of the stepped load (P̄ under pressure control, V̄ under voltage control), None if 0."""
    ld = scene.loading
    value = ld.P if ld.control == "P" else ld.V
    return None if value == 0.0 else float(value)


def _first(family: trace.Family, u: float, modes, load: float | None):
    """(present, m, λ_i) at coordinate u: does the instability occur (its first bifurcation on the path, before the
    operating load if there is one), with its mode and stretch (NaN, -1 when there is none on the path)."""
    st = family.scene.stability
    path = family.path(u)
    roots = stability.first_root_table([path], modes, family.electrical, st.scan_points, 1e-8,
                                       family.steps_per_decay)[0]
    found = np.isfinite(roots)
    if not found.any():
        return False, -1, math.nan
    k = int(np.argmin(np.where(found, family.direction * roots, np.inf)))
    lam = float(roots[k])
    if load is None:
        return True, int(modes[k]), lam
    P, V = path.loads(np.array([lam]))
    reached = P[0] if family.scene.loading.control == "P" else V[0]
    # before the operating load: under pressure control in compression the load falls below P̄_op, otherwise it
    # rises beyond it
    sense = -1.0 if family.side == "compression" and family.scene.loading.control == "P" else 1.0
    return bool(sense * (reached - load) <= 0.0), int(modes[k]), lam


def _status(family, u, modes, load):
    try:
        return _first(family, u, modes, load)
    except InputError:
        return None                      # no path at this value (e.g. it starts beyond the locking limit)


def bracket(family: trace.Family, modes, load, u0: float, bounds=None):
    """Coordinates (u_in, u_out) close to the boundary: the instability present at u_in, absent at u_out, found by
    steps of growing length away from u0 (both ways, the nearer boundary first; a radius ratio's step beyond 1 looks
    at the monolayer t = 1 instead) and bisection; with the state at u_in.  InputError if the status does not change
    within the parameter's range."""
    lo, hi = bounds or trace.parameter_bounds(family.name)
    closed = family.name in ("te", "td") and hi >= 1.0            # t = 1, a monolayer, is a radius ratio too
    inside = lambda u: lo < family.value(u) < hi or (closed and family.value(u) == 1.0)
    first = _status(family, u0, modes, load)
    if first is None:
        raise InputError(f"no loading path at {family.name} = {family.value(u0):g}")
    edge = family.coordinate(1.0) if closed else math.inf
    step, tried = FIRST_STEP, [family.value(u0)]
    for _ in range(MAX_STEPS):
        for u in (u0 - step, u0 + step):
            if u0 < edge < u and 1.0 not in tried:
                u = edge                   # a step beyond t = 1 looks at the monolayer itself, once
            if not inside(u) or (u == edge and 1.0 in tried):
                continue
            other = _status(family, u, modes, load)
            tried.append(family.value(u))
            if other is not None and other[0] != first[0]:
                a, sa, b = (u0, first, u) if first[0] else (u, other, u0)
                while abs(b - a) > NARROW:
                    mid = 0.5 * (a + b)
                    sm = _status(family, mid, modes, load)
                    if sm is None:
                        break
                    if sm[0]:
                        a, sa = mid, sm
                    else:
                        b = mid
                return a, b, sa
        step *= STEP_GROWTH
    where = "the whole path" if load is None else "the operating load"
    raise InputError(f"the instability keeps its status (present: {first[0]}, up to {where}) for {family.name} "
                     f"from {min(tried):.6g} to {max(tried):.6g}: no boundary in the range")


def design(scene: Scene, suppress: str, vary: str, bounds=None) -> dict:
    """The boundary value of `vary` at which `suppress` (DESIGN_KINDS) is just suppressed on the scene's path (module
    docstring), with the mode, the critical stretch and loads there, which side is suppressed, and the
    sensitivities {q: {"value": dv/dq, "lambda_i": dλ_i/dq}} to every other scene parameter (and to the operating
    load).  `bounds`: the values of `vary` searched (default: its whole range).  Plain data (JSON)."""
    if vary not in VARIED:
        raise InputError(f"--vary {vary}: expected one of {', '.join(VARIED)}")
    side, modes = kind_of(scene, suppress)
    family = trace.Family(scene, side, vary)
    load = operating_load(scene)
    u_in, u_out, (_, m, lam) = bracket(family, modes, load, family.coordinate(trace.parameter_value(scene, vary)),
                                       bounds)
    if load is None:
        kind, keys = "turn", (m,)
        _, seed = trace.presence(family, u_in, m, scene.stability.scan_points)
        seed = lam if not np.isfinite(seed) else seed
    else:
        kind, keys, seed = "load", (m,), lam
    try:
        u, lam = trace.solve(family, kind, keys, u_in, seed, load)
    except ConvergenceError as err:
        raise ConvergenceError(f"design: the boundary between {vary} = {family.value(u_in):.6g} (present) and "
                               f"{family.value(u_out):.6g} (suppressed) does not solve the {kind} system "
                               f"(the instability may leave through the end of the path): {err}") from None
    value = family.value(u)
    boundary = trace.scene_at(scene, vary, value)
    x = np.array([u, lam])
    sensitivities = {}
    for q in trace.SENSITIVITY_PARAMETERS + (("load",) if load is not None else ()):
        if q == vary or (q in ("V", "P") and (q == "V") != (scene.loading.control == "P")):
            continue
        if q == "gent" and boundary.material.Gd != boundary.material.Ge:
            continue
        try:
            du, dlam = trace.implicit_derivatives(boundary, side, vary, kind, keys, x, q, load)
        except InputError:
            continue                      # no room for a difference (a parameter at the edge of its range)
        dv = du * value if vary in trace.LOG_SCALED else du          # dv/dq = (dv/du)(du/dq)
        sensitivities["operating_load" if q == "load" else q] = {"value": float(dv), "lambda_i": float(dlam)}
    P, V = family.loads(np.array([u]), np.array([lam]))
    return {"suppress": suppress, "vary": vary, "value": value, "mode": int(m), "lambda_i": lam, "P": float(P[0]),
            "V": float(V[0]), "system": kind, "operating_load": load, "side": side,
            "suppressed_when": f"{vary} {'<' if family.value(u_out) < value else '>'} {value:.8g}",
            "sensitivities": sensitivities}
