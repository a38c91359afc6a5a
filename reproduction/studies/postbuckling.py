"""Post-buckling of the balloon (Section 5.3): the branches of Figs. 9-13 from a scene, kept in the results store.

A branch run on one side of a scene (pressure control at the scene's V̄) is

1. the voltage ramp at P̄ = 0 (natural continuation in V̄ from the unloaded state),
2. pseudo-arclength continuation in P̄ (`reproduction.continuation`) with the two lowest eigenvalues of the
   tangent tracked at every point, saved as a `Branch` (CSV + states) that resumes if interrupted.

Method "imperfect" (the paper's, `scene.postbuckling.shape`, `signs`, `delta_A`): before step 1 the mesh is moved
by delta A times the critical mode of the stability threshold `critical` (`fem.axisymmetric.imperfections`; the
default shape is the finite-element eigenvector of that mode at the threshold, `critical_mode`).  The threshold is
the caller's (the pipeline's impedance threshold).  Method "switch" (beyond the paper): the perfect mesh is
followed with the detection of `fem.axisymmetric.detect` to the first eigenvalue crossing, located
on the path, and the continuation restarts along +-the SLEPc null vector there (`reproduction.continuation.switching`);
an even critical mode is refused, the perfect mesh leaving the symmetric state before its eigenvalue crosses zero.

The store.  Each branch lives in `store.folder("branch", parts)` with `parts` what determines its path (geometry,
material, V̄, side, mesh, K/mu, the continuation steps, the method, the critical mode and, for the shapes taken at
it, its stretch, the signed delta A and the shape), not its stopping rules (A_max, the P̄ range, max_steps,
lambda_i_min, pole_gap_min, the first limit point): a stopping rule does not change the steps.  So a stored branch
that went further than asked is read cut at the first point where the asked rules stop it (`continuation.replay`),
one that ended on a rule the request relaxes is resumed from its last points, and one that ended because its steps
became too small is final (why a branch ended is saved with it).  The critical eigenvector is
`store.array("mode", ...)` (serial runs; under MPI each rank holds its own part and it is computed again).  A
branch request answered from the store counts one hit, one that computed counts one miss.

The amplitude A of Section 5.3 is recorded unsigned; the column A_signed carries the sign of delta A (or of the
null vector), as in the paper's diagrams.

Side by side.  `compute_runs` hands the branches, critical modes and detections that the store lacks to the process
pool (`reproduction.pool`) as jobs of `compute_job`, which fill the store; the readers then find them there.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from mpi4py import MPI

from reproduction import continuation, pool
from reproduction.continuation.branch import Branch
from reproduction.continuation.switching import BranchPoint, first_step
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem import detection
from reproduction.fem.axisymmetric import detect, imperfections
from reproduction.fem.axisymmetric.analysis import departure, instability_report, stability_stretches
from reproduction.fem.axisymmetric.eigen import EigenSolver
from reproduction.fem.axisymmetric.problem import BalloonProblem, model_for, ramp
from reproduction.fem.steps import arclength_settings, direction_of
from reproduction.log import get
from reproduction.physics import modes, radial
from reproduction.scene import Scene
from reproduction.store import Store, label_of

LOG = get(__name__)

#: What the column n_unstable of every branch counts (said in its CSV and in the summaries).
STABILITY = ("the negative eigenvalues of the tangent stiffness under pressure control (P̄ and V̄ held; the LDL^T "
             "inertia): 0 = stable, n = n unstable directions")


@dataclass
class BranchRun:
    """One post-buckling branch: `label` ("dA+1e-05", "phi+"), `sign` (+1/-1), `delta_A` (signed; None when
    switched), `result` (`continuation.Result`: `.branch`, `.status`), `csv` (the stored table, None without a
    store; it may hold more points than `result`, which is cut at the asked stop) and `problem`, the
    `BalloonProblem` on the branch's mesh (built on first use, for drawing or examining states)."""

    label: str
    sign: int
    delta_A: float | None
    result: continuation.Result
    csv: str | None
    build: Callable[[], object] = field(repr=False)
    _problem: object = field(default=None, repr=False)

    @property
    def problem(self):
        if self._problem is None:
            self._problem = self.build()
        return self._problem


# --- what the runs read from the scene ------------------------------------------------------------------------
#: The continuation of every branch, beyond the defaults of `continuation.Settings`: the cubic predictor, the two
#: tracked eigenvalues compared above a floor of 1e-2, crossings bracketed by steps of at most 2e-3, the
#: factorisation reused by the corrector (refreshed after an iteration that left more than half the residual).
BRANCH_SETTINGS = continuation.Settings(predictor="cubic", eigen_floor=1e-2, locate_ds=2e-3,
                                        reuse_factorisation=True, contraction=0.5)
#: The largest step of the perfect fundamental branch to a threshold (`critical_mode`).
THRESHOLD_DS_MAX = 0.02


def settings(scene, side: str, **changes) -> continuation.Settings:
    """The continuation of the branches (`BRANCH_SETTINGS`): arclength in the mean-displacement metric plus P̄, the
    steps, range and length of `scene.postbuckling`."""
    pb = scene.postbuckling
    limits = {"p_min": pb.P_min, "p_max": pb.P_max}
    return arclength_settings(pb, direction_of(side), BRANCH_SETTINGS, **{**limits, **changes})


def stop_rule(scene, at_fold: bool = False) -> Callable:
    """|A| > A_max, or the inner surface near the centre (lambda_i < lambda_i_min), or the poles about to touch
    (gap < pole_gap_min R_o: the model has no contact); `at_fold`: also at the first limit point, for a run read
    only up to it (`analysis.limit_point`, Koiter's law)."""
    pb = scene.postbuckling

    def stop(point) -> bool:
        d = point.data
        return (d.get("A", 0.0) > pb.A_max or d.get("lambda_i_min", 1.0) < pb.lambda_i_min
                or d.get("pole_gap", 1.0) < pb.pole_gap_min or (at_fold and d.get("event") == "fold"))

    return stop


def path_parts(scene, side: str) -> dict:
    """What determines the steps of every continuation of this scene and side (not the stopping rules)."""
    pb = scene.postbuckling
    counted = {"controls": list(pb.controls), "reservoir": pb.reservoir} if pb.controls else {}  # extra columns
    return {**scene.part("geometry", "material"), "V": scene.loading.V, "side": side, "mesh": scene.fem.mesh,
            "K": scene.fem.K, "steps": {"ds": pb.ds, "ds_min": pb.ds_min, "ds_max": pb.ds_max}, **counted}


def _check(scene, side: str) -> None:
    if scene.loading.control != "P":
        raise InputError("post-buckling branches are followed in P̄ (Section 5.3): the loading control must be P")
    if scene.fem.model != "axisymmetric":
        raise InputError(f"fem.model = {scene.fem.model!r}: the post-buckling runs use the axisymmetric model")
    direction_of(side)


# --- problems and their start ------------------------------------------------------------------------------------
def problem_for(scene, side: str, critical: dict | None = None, delta: float = 0.0, vector=None, track: int = 2,
             sign: float | None = None, comm=MPI.COMM_WORLD):
    """The model of the scene (its mesh moved by delta times the critical mode of `scene.postbuckling.shape`,
    `vector` for the eigenvector shape, if delta != 0) seen as a continuation problem in P̄."""
    model = model_for(scene, comm)
    if delta:
        _imperfect(model, scene, side, critical, delta, vector)
    pb = scene.postbuckling
    return BalloonProblem(model, "P", track=track, sign=sign, holds=pb.controls, reservoir=pb.reservoir)


def _imperfect(model, scene, side: str, critical: dict, delta: float, vector) -> None:
    """Move the model's mesh by delta times the critical mode of `scene.postbuckling.shape`."""
    shape = scene.postbuckling.shape
    if shape == "legendre":
        imperfections.legendre(model.msh, critical["m"], delta)
    elif shape == "impedance":
        state = radial.state_at_stretch(critical["lambda_i"], scene.loading.V, scene.geometry, scene.material)
        imperfections.impedance(model.msh, scene.geometry, modes.mode_at(scene, side, critical), state, delta)
    else:
        imperfections.perturb_mesh(model, vector, delta)
    model.refresh_reference()  # the surfaces and the cavity of the perturbed section


def _loaded(problem, V: float, quiet: bool = True) -> np.ndarray:
    """The state at P̄ = 0 under V̄ (the voltage ramp)."""
    return ramp(problem, "V", V, quiet) if V else problem.state()


def critical_mode(scene, side: str, critical: dict, store: Store, quiet: bool = True) -> np.ndarray:
    """The critical mode on the finite-element mesh: the SLEPc eigenvector of mode m = critical["m"] of the
    tangent on the perfect fundamental branch at the threshold lambda_i = critical["lambda_i"] (reached by
    pseudo-arclength in P̄, which passes the snap-through fold of the extension case).  Normalised like
    `eigen.EigenSolver` (max |u_R| = 1 on the outer surface), signed so that its Legendre coefficient c_m > 0."""
    def eigenvector() -> np.ndarray:
        problem = problem_for(scene, side, track=0)
        lam_c, sign = critical["lambda_i"], direction_of(side)
        result = continuation.pseudo_arclength(problem, _loaded(problem, scene.loading.V), 0.0,
                                               settings(scene, side, ds_max=THRESHOLD_DS_MAX),
                                               stop=lambda pt: sign * (pt.data["lambda_bar"] - lam_c) >= 0,
                                               label=f"{label_of(scene, side)} to the threshold", quiet=quiet)
        if result.status != "stopped":
            raise ConvergenceError(f"{label_of(scene, side)}: the fundamental branch did not reach lambda_i = "
                                   f"{lam_c} ({result.status})")
        problem.load(result.branch.state(-1), result.branch[-1].p)
        spectrum = EigenSolver(problem.model, nev=8).solve()
        pairs = [q for q in spectrum.pairs if q.mode == critical["m"]]
        if not pairs:
            raise ConvergenceError(f"{label_of(scene, side)}: no eigenvector of mode {critical['m']} among "
                                   f"{spectrum.by_mode()}")
        pair = min(pairs, key=lambda q: abs(q.value))
        return pair.vector * np.sign(pair.legendre[critical["m"]])

    if MPI.COMM_WORLD.size > 1:  # each rank holds its own entries: not a store item
        return eigenvector()
    parts, label = _mode_item(scene, side, critical)
    return store.array("mode", parts, eigenvector, label)


# --- one branch from the store ----------------------------------------------------------------------------------
def _stored(stem: Path | None, comm) -> Branch | None:
    """The branch saved at `stem`, or None (none there, or damaged: then computed again, with a warning)."""
    if stem is None or not Path(f"{stem}.csv").exists():
        return None
    try:
        return Branch.load(stem, comm.rank, comm.size)
    except (InputError, OSError, ValueError, KeyError) as err:
        LOG.warning(f"{stem}.csv: {err}; computing the branch again")
        return None


def _resumable(branch: Branch) -> bool:
    """The saved step state and the last two states of this rank are there (a branch saved by another number of
    MPI ranks is not resumable: its states are split otherwise)."""
    if branch.resume_state() is None:
        return False
    try:
        for i in (-2, -1)[-min(2, len(branch)):]:
            branch.state(i)
        return True
    except (InputError, OSError, ValueError):
        return False


def _grow(scene, side: str, store: Store, parts: dict, label: str, make_problem: Callable, start: Callable,
          quiet: bool, record: dict, at_fold: bool = False) -> tuple[continuation.Result, object, str | None]:
    """The branch of `parts`: read from the store (cut at the scene's stop, `stop_rule`), resumed, or computed.
    make_problem() builds its problem; start(problem) -> (x0, p0, initial_direction) starts a new one.
    Returns (result, problem or None if nothing was computed, csv path)."""
    comm = MPI.COMM_WORLD
    s, stop = settings(scene, side), stop_rule(scene, at_fold)
    stem = store.folder("branch", parts, f"{label_of(scene, side)}-{label}")
    csv = None if stem is None else f"{stem}.csv"
    stored = _stored(stem, comm)
    if stored is not None:
        done = continuation.replay(stored, s, stop)
        if done is not None:
            store.hits += 1
            return done, None, csv
    store.misses += 1
    problem = make_problem()
    if stored is not None and _resumable(stored):
        branch, x0, p0, first = stored, None, None, None
        problem.model.set_loads(V=scene.loading.V)  # the resumed states hold the ramped voltage
    else:
        if stored is not None:
            LOG.warning(f"{csv}: its last states are missing, damaged or split over another number of MPI ranks; "
                        "computing the branch again")
        branch = Branch(stem, parameter="P", parameters={"parts": parts, "dofs": problem.model.n_dofs,
                                                         "n_unstable": STABILITY, **record},
                        rank=comm.rank, size=comm.size)
        x0, p0, first = start(problem)
    title = f"t^e={scene.geometry.te:g} {side} {label.replace('dA', 'dA=')}"
    result = continuation.pseudo_arclength(problem, x0, p0, s, branch=branch, stop=stop, initial_direction=first,
                                           label=title, watch="A", quiet=quiet)
    # the compute time of the branch over all its runs, and its factorisations and SLEPc solves (make bench)
    spent = result.branch.parameters.get("cost", {"seconds": 0.0, "factorisations": 0, "eigen": 0})
    result.branch.parameters["cost"] = {"seconds": spent["seconds"] + result.seconds,
                                        "factorisations": spent["factorisations"] + problem.counts["factorisations"],
                                        "eigen": spent["eigen"] + problem.counts["eigen"]}
    if result.status.startswith("step too small") and comm.size == 1 and problem.track:
        # the path cannot be followed further: what the tangent looks like there (docs/postbuckling.md)
        result.branch.parameters["end"] = instability_report(problem, result.branch.state(-1), result.branch[-1].p)
    if stem is not None:
        result.branch.save_table()
    return result, problem, csv


# --- the runs of one side -----------------------------------------------------------------------------------------
def _imperfection(scene, critical: dict) -> dict:
    """What of the critical mode the imperfection depends on: m and the shape, and for the shapes taken at the
    threshold its stretch."""
    pb = scene.postbuckling
    mode = {"m": critical["m"], "shape": pb.shape}
    if pb.shape != "legendre":
        mode["lambda_i"] = critical["lambda_i"]
    return mode


def _imperfect_parts(scene, side: str, critical: dict, delta: float) -> tuple[dict, str]:
    """(store parts, label) of the imperfect branch of signed amplitude delta."""
    return ({**path_parts(scene, side), "method": "imperfect", **_imperfection(scene, critical), "delta_A": delta},
            f"dA{delta:+g}")


def branch_runs(scene, side: str, critical: dict, store: Store, quiet: bool = True,
                at_fold: bool = False) -> list[BranchRun]:
    """The post-buckling branches of Section 5.3 of `scene` on `side`, from the stability threshold `critical`
    ({m, lambda_i, P, V}): one per sign of `scene.postbuckling.signs` (method "imperfect") or +-phi ("switch").
    `at_fold`: the imperfect branches end at their first limit point too (`stop_rule`; what Koiter's law reads of
    them).  Branches not yet in the store are first computed side by side (`compute_runs`)."""
    _check(scene, side)
    compute_runs([(scene, side, critical)], store, quiet=quiet, at_fold=at_fold)
    if scene.postbuckling.method == "switch":
        return _switched(scene, side, critical, store, quiet)[0]
    pb = scene.postbuckling
    vector = critical_mode(scene, side, critical, store, quiet) if pb.shape == "eigenvector" else None
    mode = _imperfection(scene, critical)
    runs = []
    for delta in pb.deltas:
        parts, label = _imperfect_parts(scene, side, critical, delta)

        def make(delta=delta):
            return problem_for(scene, side, critical, delta, vector, sign=delta)

        result, problem, csv = _grow(scene, side, store, parts, label, make,
                                     lambda problem: (_loaded(problem, scene.loading.V), 0.0, None), quiet,
                                     {"imperfection": {**mode, "delta_A": delta}, "impedance": critical}, at_fold)
        runs.append(BranchRun(label, int(math.copysign(1, delta)), delta, result, csv, make, problem))
    return runs


def _switched(scene, side: str, critical: dict, store: Store, quiet: bool) -> tuple[list[BranchRun], dict]:
    """Method "switch": the perfect mesh to its first located crossing, then +-the null vector there.
    Returns (the two runs, the crossing {m, P, lambda_i, purity, fundamental_csv})."""
    if critical["m"] % 2 == 0:
        raise InputError(f"switch: the critical mode m = {critical['m']} is even and the perfect mesh leaves the "
                         "symmetric state before its eigenvalue crosses zero (docs/postbuckling.md); use the "
                         "imperfect mesh (method imperfect)")
    base = {**path_parts(scene, side), "method": "switch"}
    shared: dict = {}

    def problem():
        if "problem" not in shared:
            shared["problem"] = problem_for(scene, side, track=2, sign=1.0)
        return shared["problem"]

    def crossing() -> dict:
        """The first crossing of the perfect fundamental branch (computed once; its summary is stored)."""
        if "located" not in shared:
            shared["located"] = _crossing(scene, side, store, quiet)
        return shared["located"]

    runs = []
    for sign in (1, -1):
        label = f"phi{'+' if sign > 0 else '-'}"

        def start(prob, sign=sign):
            prob.model.set_loads(V=scene.loading.V)  # the located state holds the ramped voltage
            return _off_the_crossing(prob, crossing(), sign, settings(scene, side))

        def make(sign=sign):
            prob = problem()
            prob.sign = float(sign)
            return prob

        result, prob, csv = _grow(scene, side, store, {**base, "sign": sign}, label, make, start, quiet,
                                  {"switch": {"sign": sign}})
        runs.append(BranchRun(label, sign, None, result, csv,
                              lambda sign=sign: problem_for(scene, side, track=2, sign=float(sign)), prob))
    found, summary = store.get("crossing", base, label_of(scene, side))
    if not found:
        located = crossing()
        summary = store.put("crossing", base, {k: v for k, v in located.items() if k != "x"}, label_of(scene, side))
    return runs, summary


def _crossing(scene, side: str, store: Store, quiet: bool) -> dict:
    """Follow the perfect mesh from the unloaded state (into the store) until the detection locates the first
    crossing of a mode m >= 1: {m, P, lambda_i, purity, fundamental_csv, x}."""
    problem = problem_for(scene, side, track=2)
    by_mode = detect.modes_event(problem)
    s = settings(scene, side)
    stem = store.folder("branch", {**path_parts(scene, side), "method": "switch", "branch": "fundamental"},
                        f"{label_of(scene, side)}-fundamental")
    comm = MPI.COMM_WORLD
    branch = Branch(stem, parameter="P", parameters={"fundamental": True, "dofs": problem.model.n_dofs},
                    rank=comm.rank, size=comm.size)
    rule = stop_rule(scene)
    found = lambda: [e for e in by_mode.found if e.label != "0" and e.kind == "crossing"]
    result = continuation.pseudo_arclength(problem, _loaded(problem, scene.loading.V), 0.0, s, branch=branch,
                                           stop=lambda pt: bool(found()) or rule(pt), events=[by_mode],
                                           label=f"{label_of(scene, side)} fundamental", watch="lambda_bar",
                                           quiet=quiet)
    if not found():
        raise InputError(f"switch: no eigenvalue crossing (other than a fold) on the fundamental branch; it stopped: "
                         f"{result.status}, at P̄ = {result.branch[-1].p:.6g}")
    event = found()[0]
    pair = min((q for q in problem.spectrum(event.x, event.p).pairs if q.mode == int(event.label)),
               key=lambda q: abs(q.value))
    return {"m": int(event.label), "P": event.p, "lambda_i": event.data["lambda_bar"], "purity": pair.purity,
            "fundamental_csv": None if stem is None else f"{stem}.csv", "x": event.x}


def _off_the_crossing(problem, crossing: dict, sign: int, s: continuation.Settings):
    """(x0, p0, direction) of the first point off the crossing along sign * phi (`continuation.switching`'s
    first step)."""
    return first_step(problem, BranchPoint(crossing["x"], crossing["P"], 0.0, 0.0, 0), sign, s)


# --- the normal form of the bifurcation and the imperfection law it predicts ------------------------------------------
def normal_form(scene, side: str, critical: dict, store: Store, quiet: bool = True) -> dict:
    """The first bifurcation of the scene's perfect mesh on `side` (`detect.fundamental`: a located crossing, or
    the near miss of an even mode), its Koiter normal form (`normal_form.koiter`) and the limit points that form
    predicts for the scene's imperfection of amplitude delta (docs/postbuckling.md, "Normal forms"):

        transcritical:  |P̄_s - P̄_c| = C |delta|^(1/2),   C = sqrt(2 |a3 f|) / |c2|,
        pitchfork:      |P̄_s - P̄_c| = C |delta|^(2/3),   C = (3/2) |f|^(2/3) |b4/3|^(1/3) / |c2|,

    f = -phi^T dR/d(delta), the force of the imperfection on the mode: the residual of the critical state on the
    mesh moved by the imperfection, per unit delta (the limit point exists for the sign of delta with
    a3 f delta < 0 at a transcritical point, for both at a subcritical pitchfork).  Plain data {m, P, lambda_i,
    located_as, kind, normal_form, forcing, exponent, C}, kept in the store."""
    parts = {**path_parts(scene, side), "normal form": _imperfection(scene, critical), "fem": scene.part("fem")["fem"]}

    def compute() -> dict:
        path = detect.fundamental(scene, side, lambda msg: None, quiet=quiet)
        lo, hi = path.window
        events = [e for e in path.result.located if e.label != "0" and lo <= e.data["lambda_bar"] <= hi]
        if not events:
            raise ConvergenceError(f"{label_of(scene, side)}: no bifurcation on the perfect mesh's fundamental path "
                                   f"({path.result.status})")
        event, problem = events[0], path.problem
        heading = float(np.sign(path.result.branch[event.index].data["tangent_p"]))
        found = detect.event_record(event, problem, heading)
        m = found["m"]
        pair = min((q for q in problem.spectrum(event.x, event.p).pairs if q.mode == m), key=lambda q: abs(q.value))
        phi = pair.vector * np.sign(pair.legendre[m])
        f = _forcing(scene, side, critical, problem, event.x, event.p, phi, store)
        form = found["normal_form"]
        if found["kind"] == "transcritical":
            exponent, C = 0.5, math.sqrt(2.0 * abs(form["a3"] * f)) / abs(form["c2"])
        else:
            exponent, C = 2.0 / 3.0, 1.5 * abs(f) ** (2 / 3) * abs(form["b4"] / 3.0) ** (1 / 3) / abs(form["c2"])
        return {**{k: found[k] for k in ("m", "P", "lambda_i", "located_as", "kind", "normal_form")},
                "forcing": f, "exponent": exponent, "C": C}

    return store.memo("fem", parts, compute, f"{label_of(scene, side)}-normal-form")


def _forcing(scene, side: str, critical: dict, problem, x: np.ndarray, p: float, phi: np.ndarray,
             store: Store) -> float:
    """f = -phi^T dR/d(delta) at the state (x, p) of the perfect mesh's `problem`: the residual of that state on
    its mesh moved by +-delta A times the imperfection (central difference; the perfect mesh's residual there is
    zero), each move from the perfect nodes, which are put back after."""
    pb = scene.postbuckling
    vector = critical_mode(scene, side, critical, store) if pb.shape == "eigenvector" else None
    model = problem.model
    nodes = model.msh.geometry.x
    perfect = nodes.copy()
    model.set_loads(V=scene.loading.V)
    residuals = []
    try:
        for delta in (pb.delta_A, -pb.delta_A):
            nodes[:] = perfect
            _imperfect(model, scene, side, critical, delta, vector)
            residuals.append(problem.residual(x, p))
    finally:
        nodes[:] = perfect
        model.refresh_reference()
    comm = MPI.COMM_WORLD
    dR = (residuals[0] - residuals[1]) / (2 * pb.delta_A)
    return -comm.allreduce(float(np.dot(phi[: len(dR)], dR)), op=MPI.SUM)


# --- the summary of the postbuckling command ------------------------------------------------------------------------
def follow(scene, side: str, critical: dict, store: Store, quiet: bool = False, runs_out: list | None = None) -> dict:
    """The post-buckling branches of one side and what they say: the case, the method, the threshold (m, P_c,
    lambda_i_c), the DOFs and per branch its status, points, departure P̄ (and its offset P̄/P̄_c - 1), largest
    |A|, CSV, its stretches of one stability (`analysis.stability_stretches`) and, where it could not be followed
    further, the state of the tangent there (`end`)."""
    pb = scene.postbuckling
    g, mat = scene.geometry, scene.material
    summary = {"te": g.te, "td": g.td, "mu_ratio": mat.mu_ratio, "V": scene.loading.V, "side": side,
               "mesh": scene.fem.mesh, "K": scene.fem.K, "P_range": [pb.P_min, pb.P_max], "A_max": pb.A_max,
               "method": pb.method, "m": critical["m"], "P_c": critical["P"], "lambda_i_c": critical["lambda_i"]}
    if pb.method == "switch":
        runs, crossing = _switched(scene, side, critical, store, quiet)
        summary.update(crossing_m=crossing["m"], crossing_P=crossing["P"],
                       fundamental_csv=crossing["fundamental_csv"])
    else:
        runs = branch_runs(scene, side, critical, store, quiet)
    if runs_out is not None:  # the runs themselves, for a caller that reads their states (`studies.fields`)
        runs_out.extend(runs)
    rows = []
    for run in runs:
        row = {"branch": run.label}
        if run.delta_A is None:
            row["sign"], start = run.sign, crossing["P"]  # a switched branch leaves at the located crossing
        else:
            row["delta_A"] = run.delta_A
            try:
                start = departure(run.result)
            except ConvergenceError as err:  # the path never bends onto a bifurcated branch
                start, row["note"] = None, str(err)
        branch = run.result.branch
        row.update(status=run.result.status, points=len(branch), departure_P=start,
                   departure_offset=None if start is None else start / critical["P"] - 1.0,
                   max_abs_A=float(np.nanmax(branch.column("A"))), csv=run.csv, end=branch.parameters.get("end"),
                   stability=stability_stretches(run.result))
        rows.append(row)
    summary.update(dofs=runs[0].result.branch.parameters.get("dofs"), n_unstable=STABILITY, branches=rows)
    return summary


# --- side by side ---------------------------------------------------------------------------------------------------
def compute_runs(items, store: Store, workers: int | None = None, quiet: bool = True, at_fold: bool = False) -> None:
    """Compute into the store, side by side in worker processes (`reproduction.pool`), what the (scene, side,
    critical) `items` need and the store cannot answer yet: the critical modes, then every branch (one job per
    sign; a switched pair is one job), and the finite-element detection of a scene that asks "fem" (critical
    None).  `workers`: how many processes (default the least `postbuckling.workers` of the scenes, at most the
    cores); with one, fewer than two jobs, no store or under MPI nothing is done here and the callers compute as
    they read.  `at_fold`: the imperfect branches only to their first limit point (`stop_rule`).  A job a worker
    could not do is left to them."""
    if store.root is None or MPI.COMM_WORLD.size > 1 or not items:
        return
    workers = workers or min(scene.postbuckling.workers for scene, _, _ in items)
    workers = min(workers, os.cpu_count() or 1)
    jobs: dict[str, pool.Job] = {}
    for scene, side, critical in items:
        for job in _jobs(scene, side, critical, store, quiet, at_fold):
            jobs.setdefault(job.key, job)
    # side by side only if two jobs can run at once (two without needs, or two that are not critical modes)
    if workers < 2 or (sum(not j.needs for j in jobs.values()) < 2
                       and sum(j.argument["kind"] != "mode" for j in jobs.values()) < 2):
        return
    done = pool.run_jobs(list(jobs.values()), workers, "finite elements side by side", quiet)
    store.misses += sum(job.error is None for job in done)


def _jobs(scene, side: str, critical: dict | None, store: Store, quiet: bool, at_fold: bool = False) -> list[pool.Job]:
    """The jobs that the store cannot answer yet for one scene and side (see `compute`): `compute_job` of a spec."""
    base = {"scene": scene.to_dict(), "side": side, "critical": critical, "quiet": quiet, "store": str(store.root)}
    name = f"{label_of(scene, side)}"

    def job(key: str, spec: dict, needs: tuple = (), cost: float = 1.0) -> pool.Job:
        return pool.Job(key, compute_job, {**base, **spec}, needs, cost)

    if critical is None:  # the detection of the "fem" ask
        return [] if detection.stored(scene, side, store) else [job(f"{name} detection", {"kind": "fem"}, cost=50.0)]
    _check(scene, side)
    pb = scene.postbuckling
    cost = 1.0 + 10.0 * min(pb.A_max, 1.0) * {"coarse": 1.0, "default": 2.0, "paper": 5.0}[scene.fem.mesh]
    if pb.method == "switch":
        return [job(f"{name} switch", {"kind": "branch", "signs": "both"}, cost=2 * cost)]
    jobs, needs = [], ()
    if pb.shape == "eigenvector" and not _mode_stored(scene, side, critical, store):
        jobs.append(job(f"{name} mode m={critical['m']}", {"kind": "mode"}, cost=100.0))
        needs = (jobs[0].key,)
    for delta in pb.deltas:
        parts, label = _imperfect_parts(scene, side, critical, delta)
        stem = store.folder("branch", parts, f"{label_of(scene, side)}-{label}")
        stored = _stored(stem, MPI.COMM_WORLD)
        if stored is None or continuation.replay(stored, settings(scene, side), stop_rule(scene, at_fold)) is None:
            jobs.append(job(f"{name} {label}", {"kind": "branch", "signs": "+" if delta > 0 else "-",
                                                "at_fold": at_fold}, needs, cost))
    return jobs


def _mode_item(scene, side: str, critical: dict) -> tuple[dict, str]:
    """(store parts, label) of the critical eigenvector."""
    return ({**path_parts(scene, side), "m": critical["m"], "lambda_i": critical["lambda_i"]},
            f"{label_of(scene, side)}-m{critical['m']}")


def _mode_stored(scene, side: str, critical: dict, store: Store) -> bool:
    return Path(f"{store.path('mode', *_mode_item(scene, side, critical))}.npy").exists()


def compute_job(spec: dict) -> None:
    """Do one job of `compute` (in a worker process): its result goes into the store at spec["store"]."""
    scene, side, critical, store = Scene.from_dict(spec["scene"]), spec["side"], spec["critical"], Store(spec["store"])
    if spec["kind"] == "fem":
        detection.detections(scene, store, log=(lambda msg: None) if spec["quiet"] else None)
    elif spec["kind"] == "mode":
        critical_mode(scene, side, critical, store, spec["quiet"])
    else:
        branch_runs(scene.replace(postbuckling={"signs": spec["signs"], "workers": 1}), side, critical, store,
                    spec["quiet"], spec.get("at_fold", False))
