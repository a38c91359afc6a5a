"""Bifurcation detection on the finite-element fundamental branch by the eigenvalues of the tangent.

Independent of the impedance method: only the model, the continuation and SLEPc are used.

The path.  The model (`problem.BalloonProblem`) is followed by the project's one continuation engine,
`reproduction.continuation.pseudo_arclength`, in the load the scene's loading controls: P̄ at fixed V̄
(control "P"; V̄ is first ramped at P̄ = 0) or V̄ at fixed P̄ (control "V"; P̄ first ramped at V̄ = 0).  The
arclength passes the snap-through folds of either load.  Beyond the paper, the charge Q̄ at fixed P̄, the gas
amount n̄ or the cavity volume v̄ at fixed V̄ (controls "Q", "gas", "volume", from zero charge or gas or the
load-free volume: `controlled`), and P̄ at a held charge or V̄ at a held gas amount (scenes with control
P and a charge, or control V and a gas amount: `controlled.holding`); a control changes the stability
along m = 0 only, so there the modes' test functions are m >= 1 only, the folds are the stepped load's (bracketed
by the continuation) and the normal form is the bordered one (`normal_form.koiter`: its second-order correction
has m = 0 content, which the control changes).  The path ends where the mean inner stretch
lambda_bar = (V_cav/V_cav(0))^(1/3) leaves the stretch window (`loading.lambda_range`, else the range the
material allows), after `fem.max_bifurcations` bifurcations, or where it leaves the fundamental branch.

Events.  At every point SLEPc gives the eigenvalues nearest zero of the tangent with the loads held (the
stability operator, eigen.py) and the Legendre mode m of each eigenvector; the detection is a
`continuation.Event` with one test function per m, the eigenvalue of that mode nearest zero.

* A crossing (the eigenvalue of m changes sign between two points) is located on the path to 1e-8 in the load
  (Brent on the arclength).  m = 0 (phi radially symmetric, dV_cav[phi] != 0) is a fold of the load: tau_p
  changes sign there.  m >= 1 (dV_cav[phi] = 0 by the orthogonality of the Legendre polynomials) with the path
  going on through it is a bifurcation; for odd m it is exact, the mesh being mirror symmetric about the
  equator (the discrete fundamental branch has no odd-m content).
* The discrete fundamental branch is not exactly spherical: the axisymmetric discretisation error near the poles
  has small even-m content, so an even-mode bifurcation of the discrete model is imperfect.  Near it the path
  either turns at a limit point where the eigenvalue of m crosses zero (a crossing with tau_p changing sign)
  or bends smoothly onto the bifurcated branch, the eigenvalue dipping towards zero and rising again without a
  sign change: a near miss, located at the minimum of |eigenvalue| on the path (to the rounding of the
  eigenvalue, about 1e-6 in the load; its distance from zero is reported as `eigenvalue_gap`).  Either way the
  path has left the fundamental branch there, and the detection ends.

Bifurcations and folds are listed in the order met along the path; `first` names the first bifurcation.  A run
that stalls (continuation steps below ds_min) before any bifurcation raises ConvergenceError with where it
stopped: a stall is never "no bifurcation".
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from reproduction import continuation
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.axisymmetric import normal_form
from reproduction.fem.axisymmetric.controlled import ControlledProblem, holding
from reproduction.fem.axisymmetric.problem import BalloonProblem, model_for, ramp
from reproduction.fem.fields import write_states
from reproduction.fem.steps import arclength_settings, direction_of
from reproduction.log import get
from reproduction.physics.radial import stretch_window
from reproduction.scene import INFLATING_CONTROLS

LOG = get(__name__)
#: A near miss: the eigenvalue's local minimum is below this fraction of the largest magnitude it had on the path.
NEAR_MISS = 0.05
LOCATE_TOL = 1e-8


def _check(scene, side: str) -> None:
    ld = scene.loading
    if scene.fem.model != "axisymmetric":
        raise InputError(f"fem.model = {scene.fem.model!r}: the axisymmetric detection does not do the 3D model")
    if len(ld.bordering) > 1:
        raise InputError(f"control {ld.control!r} at a held {ld.held}: the finite-element detection steps one of "
                         "the charge, the gas amount or the volume at a held P̄ or V̄, or P̄ or V̄ at a held one")
    if side not in ("compression", "extension"):
        raise InputError(f"side {side!r}: expected compression or extension")
    if ld.control in INFLATING_CONTROLS and side != "extension":
        raise InputError(f"a path that steps {ld.control} only inflates: side must be extension")


def modes_event(problem, with_m0: bool = True) -> continuation.Event:
    """The test functions of the detection: {m: the eigenvalue of mode m nearest zero} at each point (without
    m = 0 on a controlled path, where the eigenvalue of K for m = 0 is not the control's stability: its folds
    are the continuation's)."""
    def values(x, p):
        return {m: v for m, v in problem.spectrum(x, p).by_mode().items() if with_m0 or m != 0}

    return continuation.Event("mode", values, LOCATE_TOL, NEAR_MISS)


def event_record(found: continuation.Located, problem, direction: float, forms=None) -> dict:
    """A located event as plain data: a fold (m = 0) or a bifurcation (m >= 1, with its purity, its Koiter normal
    form `normal_form` and `kind`: transcritical, pitchfork-subcritical or pitchfork-supercritical;
    `reproduction.fem.axisymmetric.normal_form`), `direction` the sign of the load's change along the path there."""
    m, d = int(found.label), found.data
    out = {"P": float(d["P"]), "V": float(d["V"]), "lambda_i": float(d["lambda_bar"]),
           "eigenvalue_gap": abs(float(found.value)), "sign_change": found.kind != "near miss",
           "located_as": found.kind, "path_turns": bool(found.turned),
           "tolerance": LOCATE_TOL if found.kind == "crossing" else None}
    if m == 0:
        return {**out, "dload_sign_change": bool(found.turned)}
    pair = min((q for q in problem.spectrum(found.x, found.p).pairs if q.mode == m), key=lambda q: abs(q.value))
    out.update(m=m, purity=pair.purity, imperfect=imperfect(found))
    if hasattr(problem, "control"):  # a bordered path: its stepped load too (the normal form is the bordered one)
        out[problem.stepped] = float(found.p)
    vector = pair.vector * np.sign(pair.legendre[m])  # c_m > 0: the sign of a +delta A imperfection
    form = normal_form.koiter(problem, found.x, found.p, vector, direction, forms)
    return {**out, "kind": form["kind"], "normal_form": form}


def _bracketed_fold(branch, point, load: str) -> dict:
    """A fold of a controlled path's stepped load, between the point flagged and the one before it: a maximum
    where the load was rising before it (the larger of the two values), else a minimum (the smaller)."""
    before = branch.points[branch.points.index(point) - 1]
    d = point.data
    maximum = before.data["tangent_p"] > 0
    return {"P": float(d["P"]), "V": float(d["V"]), load: float((max if maximum else min)(point.p, before.p)),
            "kind": "maximum" if maximum else "minimum", "lambda_i": float(d["lambda_bar"]),
            "located_as": "bracketed", "lambda_i_bracket": [float(before.data["lambda_bar"]), float(d["lambda_bar"])]}


def imperfect(found: continuation.Located) -> bool:
    """A bifurcation of the discrete model that is not exact: the path went round it (near miss), jumped the gap
    between its two halves (jump) or turned at its limit point: it has left the fundamental branch there."""
    return found.kind != "crossing" or bool(found.turned)


def detect(scene, side: str, log=None, xdmf: str | None = None, comm=MPI.COMM_WORLD, mesh=None, keep=None) -> dict:
    """The bifurcations and folds of the finite-element fundamental branch of `scene` on `side`.

    Reads the geometry, material, loading (control, fixed load, lambda_range) and `scene.fem` (mesh, K, ds,
    ds_min, ds_max, max_steps, max_bifurcations, nev); `mesh` (a name or `mesh.Density`) overrides the mesh
    (accuracy studies).  Returns plain data: `bifurcations` [{P, V, lambda_i, m, purity, eigenvalue_gap,
    sign_change, path_turns, imperfect, tolerance, kind, normal_form}] and `folds` [{P, V, lambda_i, ...,
    dload_sign_change}] in the order met along the path, `first` (the first bifurcation, or None with a
    `reason`), the status, the DOF count, the costs and the branch points.  `xdmf`: write the state and the mode
    at the first bifurcation.  `keep(problem, result, events)`, if given, sees the path and its bifurcations'
    located events (for the fields, `fem.fields.detection_arrays`)."""
    rank0 = comm.rank == 0
    quiet = log is not None or not rank0
    if log is None:
        log = LOG.info if rank0 else (lambda msg: None)  # progress lines (`reproduction.log`)
    start = time.perf_counter()
    path = fundamental(scene, side, log, comm, mesh, quiet)
    problem, result, modes, (lo, hi) = path.problem, path.result, path.modes, path.window
    model, f, load = problem.model, scene.fem, scene.loading.control
    other, fixed = scene.loading.held, scene.loading.fixed
    controlled = hasattr(problem, "control")  # a bordered path: its folds are those of the stepped load
    folds, bifurcations, first, located = [], [], None, []
    forms = None
    for event in result.located:  # in the order met along the path
        if len(bifurcations) >= f.max_bifurcations:
            break
        if not lo <= event.data["lambda_bar"] <= hi or (event.label == "0" and event.kind == "near miss"):
            continue  # outside the window, or a flat stretch of the load (not a fold)
        if event.label != "0" and forms is None:
            forms = normal_form.NormalForm(model)
        heading = float(np.sign(result.branch[event.index].data["tangent_p"]))
        found = event_record(event, problem, heading, forms)
        (folds if event.label == "0" else bifurcations).append(found)
        if event.label != "0":
            located.append(event)
            first = event if first is None else first
        kind = f"bifurcation m = {event.label} ({found['kind']})" if event.label != "0" else "fold"
        log(f"  {kind} at {load}̄ = {found[load]:.8f}, lambda_i = {found['lambda_i']:.6f}"
            + ("" if found["sign_change"] else f" (near miss, gap {found['eigenvalue_gap']:.3g})"))
    if controlled:  # the folds of the stepped load: where the continuation's dp/ds changed sign
        folds = [_bracketed_fold(result.branch, pt, load) for pt in result.branch.events("fold")
                 if lo <= pt.data["lambda_bar"] <= hi]
    status = _status(result, bifurcations, f.max_bifurcations, lo, hi, load)
    if keep is not None:
        keep(problem, result, located)
    if xdmf and first is not None:
        pair = min((q for q in problem.spectrum(first.x, first.p).pairs if q.mode == int(first.label)),
                   key=lambda q: abs(q.value))
        state = problem.split(first.x)[0] if controlled else first.x
        write_states(model, xdmf, [("critical", state)], modes=[(f"mode_{first.label}", pair.vector)])
    seconds = time.perf_counter() - start
    counts = problem.counts
    out = {"geometry": scene.part("geometry")["geometry"], "material": scene.part("material")["material"],
           "fixed": {other: fixed}, "side": side, "mesh": str(f.mesh if mesh is None else mesh), "K": f.K,
           "bifurcations": bifurcations, "folds": folds, "first": bifurcations[0] if bifurcations else None,
           "dofs": model.n_dofs, "ranks": comm.size, "seconds": seconds, "status": status,
           "newton_seconds_per_iteration": problem.seconds["newton"] / max(1, counts["factorisations"]),
           "eigen_seconds_per_solve": problem.seconds["eigen"] / max(1, counts["eigen"]),
           "points": [_point(pt, modes) for pt in result.branch]}
    if not bifurcations:
        out["reason"] = (f"no bifurcation of the finite-element fundamental branch between lambda_i = "
                         f"{result.branch[0].data['lambda_bar']:.6g} and {result.branch[-1].data['lambda_bar']:.6g} "
                         f"({status})")
    return out


@dataclass
class Path:
    """The fundamental path as the detection follows it: the problem, the continuation's result, the event of
    the modes' test functions (its located events in `result.located`) and the window of lambda_bar."""

    problem: object
    result: continuation.Result
    modes: continuation.Event
    window: tuple[float, float]


def fundamental(scene, side: str, log, comm=MPI.COMM_WORLD, mesh=None, quiet: bool = True) -> Path:
    """Follow the perfect mesh's fundamental path of `scene` on `side` from the load-free start (the fixed load
    ramped first) until the stretch window ends or the bifurcations `detect` looks for are found (`log(text)`
    takes the set-up line; `quiet`: no progress lines)."""
    _check(scene, side)
    ld, f = scene.loading, scene.fem
    load = ld.control
    start = time.perf_counter()
    model = model_for(scene, comm, mesh)
    other, fixed = ld.held, ld.fixed
    controlled, held_control = load not in ("P", "V"), other not in ("P", "V")
    problem = BalloonProblem(model, other if controlled else load, track=0, nev=f.nev)
    log(f"detect: {model.n_dofs} DOFs, mesh {f.mesh if mesh is None else mesh}, set up in "
        f"{time.perf_counter() - start:.1f} s")
    # the fixed load first, at zero of the stepped one (the ramp's states are not the path's: no counts there)
    if fixed != 0.0 and not held_control:
        ramp(problem, other, fixed)
    if controlled:   # the freed load joins the unknowns; the path starts at the state reached
        problem = ControlledProblem(problem, load, ld.reservoir)
    elif held_control:  # a held charge or gas amount, reached at zero of the stepped load, then P̄ or V̄ stepped
        problem = holding(problem, other, fixed, load, ld.reservoir, quiet)
    x0, p0 = problem.state(), problem.p
    lo, hi = stretch_window(scene)
    direction = direction_of(side)
    modes = modes_event(problem, with_m0=not ld.bordering)

    def bifurcation(event) -> bool:
        return event.label != "0" and lo <= event.data["lambda_bar"] <= hi

    def stop(point) -> bool:
        lam = point.data["lambda_bar"]
        if (lam <= lo) if direction < 0 else (lam >= hi):
            return True
        found = [e for e in modes.found if bifurcation(e)]
        return len(found) >= f.max_bifurcations or any(imperfect(e) for e in found)

    settings = arclength_settings(f, direction)
    result = continuation.pseudo_arclength(problem, x0, p0, settings, stop=stop, events=[modes],
                                           label=f"detect {side}", watch="lambda_bar", quiet=quiet)
    return Path(problem, result, modes, (lo, hi))


def _status(result, bifurcations: list, wanted: int, lo: float, hi: float, load: str) -> str:
    """Why the path ended, in words; a stall before any bifurcation is an error (never "no bifurcation")."""
    last = result.branch[-1]
    where = f"lambda_i = {last.data['lambda_bar']:.6g}, {load}̄ = {last.p:.6g}"
    if result.status.startswith("step too small"):
        if not bifurcations:
            raise ConvergenceError(f"the finite-element fundamental branch stalled at {where} after "
                                   f"{result.steps} steps, before any bifurcation: {result.status} (a smaller "
                                   "fem.ds_min or another mesh may pass it)")
        return f"stalled at {where} after {len(bifurcations)} bifurcation(s): {result.status}"
    if result.status == "stopped":
        if bifurcations and (len(bifurcations) >= wanted or bifurcations[-1]["imperfect"]):
            return "bifurcation found"
        return f"reached the end of the stretch range ({lo:.6g}, {hi:.6g}) at {where}"
    return f"{result.status} at {where}"


def _point(point, modes: continuation.Event) -> dict:
    d = point.data
    return {"lambda_bar": d["lambda_bar"], "P": d["P"], "V": d["V"], "A": d["A"], "n_unstable": d.get("n_unstable"),
            "lambda_i_min": d["lambda_i_min"], "lambda_i_max": d["lambda_i_max"], "tangent_p": d["tangent_p"],
            "eigenvalues": dict(sorted(modes.of(point).items(), key=lambda kv: int(kv[0])))}
