"""The pipeline: a scene in, the answer to each of its asks out, computed once and kept in the results store.

`run(scene, store)` computes exactly `scene.asks`, and only the physics the scene has:

* "fundamental": the radially symmetric equilibria at the scene's loads (or the state at `loading.lambda_i`) and
  the loading curve over the admissible stretch range (Section 2.2; `reproduction.physics.radial`);
* "limit_points": the limit points of the loading curve (snap-through), with a reason when there is none;
* "stability": per side of the loading path, the first bifurcation of every mode and the threshold (Section 3,
  the surface impedance matrix method; `reproduction.physics.stability`, `reproduction.physics.thresholds`);
* "fem": per side, the bifurcations and folds of the finite-element fundamental branch found by SLEPc alone
  (Section 5; `reproduction.fem.detection`, imported only when asked);
* "postbuckling": per side, the post-buckling branches of Section 5.3 (`reproduction.studies.postbuckling`), from
  the stability threshold of the same scene;
* "which_branch": per side, which branch the 3D balloon takes at its first (2m+1)-fold threshold: the paths of
  balloons imperfect along each isotropy type and at random (`reproduction.studies.which_branch`, settings in
  `scene.which_branch`);
* "history": the viscoelastic radial solution along `loading.history` (`reproduction.pipeline.history`);
* "physics": always: the layers and fields present and the solvers that ran.

An ask named like a module (stability, fem, postbuckling, which_branch, physics) is answered by `<ask>_answer`.

No electric unknowns exist without a voltage or a DE layer (the radial solution has Q = 0, the impedance method
the mechanical Stroh system, the finite elements no potential), no elastic layer at t^e = 1, and dolfinx is
never imported unless "fem", "postbuckling" or "which_branch" is asked.

Every answer is plain data (JSON); bulky columns (`BULKY`: the loading curve, branch points) go to CSV files and
are left out of the printed answer.  `run_many` answers a list of scenes, batching their stability searches
(walls of one kind share one vectorised impedance integration) over the process pool (`reproduction.pool`).
"""

from __future__ import annotations

import json
import math
import os
import re
import time
from typing import Any, Iterable

import numpy as np

from reproduction import pool
from reproduction.boundaries import codim2
from reproduction.errors import InputError
from reproduction.files import probe_output
from reproduction.log import progress as log_progress
from reproduction.physics import breakdown, controls, stability, thresholds
from reproduction.physics.radial import stretch_window
from reproduction.pipeline import boundary_asks
from reproduction.pipeline import history as history_ask
from reproduction.progress import Progress
from reproduction.scene import PAPER_GENT, Scene
from reproduction.store import Store, label_of, plain

#: Keys of an answer that hold bulk data: written to CSV, left out of the printed JSON.
BULKY = ("curve", "points", "series")


# --- what is present ------------------------------------------------------------------------------------
def physics_answer(scene: Scene) -> dict:
    """The layers and fields present, and the solvers that the asks run (nothing else is computed)."""
    asks = set(scene.asks)
    traced = {"trace", "design"}
    solvers = ["radial"] if asks & {"fundamental", "limit_points", "stability", "postbuckling", *traced} else []
    if asks & {"stability", "postbuckling", *traced}:
        solvers.append("impedance")
    if "trace" in asks:
        solvers.append("roots continued in a parameter")
    if "design" in asks:
        solvers.append("root-finding in a parameter")
    if asks & {"fem", "postbuckling", "which_branch"}:
        solvers.append("finite elements (dolfinx)")
    if asks & {"fem", "which_branch"}:
        solvers.append("SLEPc eigenvalues")
    if asks & {"postbuckling", "which_branch"}:
        solvers.append("pseudo-arclength continuation")
    if "history" in asks:
        solvers.append("viscoelastic time integration")
        if scene.material.viscous is not None and scene.material.viscous.solver == "fem":
            solvers.append("finite elements (dolfinx)")
    return {"layers": [name for name, present in (("de", scene.has_de_layer), ("elastic", scene.has_elastic_layer))
                       if present],
            "electric_field": scene.has_electric_field,
            "finite_elements": scene.needs_finite_elements,
            "solvers": solvers}


# --- the radially symmetric solution --------------------------------------------------------------------
def loading_curve_answer(scene: Scene) -> dict:
    """The states of the loading's path over the stretch window (`controls.states`): P̄(λ_i) at fixed V̄ (control
    P), V̄(λ_i) at fixed P̄ (control V), and so on for the charge, gas and volume controls, with Q̄ and the field
    Ē at the inner electrode (NaN where no real load holds λ_i), on a grid that is both geometric and uniform over
    the window (dense near λ_i = 1 and at large λ_i)."""
    lo, hi = stretch_window(scene)
    n = scene.numerics.curve_points
    grid = np.unique(np.concatenate([np.geomspace(lo, hi, n), np.linspace(lo, hi, n)]))
    grid = grid[(grid > lo + 1e-6 * (hi - lo)) & (grid < hi - 1e-6 * (hi - lo))]
    ld = scene.loading
    values = controls.states(grid, ld, scene.geometry, scene.material, scene.numerics.quadrature_points)
    return {key: values[key] for key in controls.state_keys(ld)}


def scene_loads(scene: Scene) -> dict:
    """The loads a scene gives: the cavity's (P̄, n̄ or v̄_cav) and the electrodes' (V̄ or Q̄)."""
    ld = scene.loading
    cavity = {"P": ("P", ld.P), "gas": ("gas", ld.gas_amount), "volume": ("volume", ld.volume)}[ld.mechanical]
    electrodes = ("V", ld.V) if ld.electrical == "V" else ("Q", ld.charge)
    return {key: value for key, value in (cavity, electrodes) if value is not None}


def failures(scene: Scene) -> dict:
    """{side: failure} of the scene's loading paths at its breakdown field, from the radial solution alone
    (`breakdown.failure` without bifurcations; the stability answer's failure includes them)."""
    g, mat, ld, q = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    return {side: breakdown.failure(controls.scene_path(scene, side), ld, g, mat, n=q) for side in ld.sides}


def fundamental_answer(scene: Scene) -> dict:
    """The equilibria at the scene's loads (`scene_loads`), or the state at `loading.lambda_i`, and the curve;
    with a breakdown field, the failure of each side's path (`failures`)."""
    g, mat, ld, q = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    curve = loading_curve_answer(scene)
    if ld.lambda_i is not None:
        out = {**controls.state_at(ld.lambda_i, ld, g, mat, q), "curve": curve}
    else:
        roots = controls.equilibria_under(ld, g, mat, ld.lambda_range, n=q)
        out = {**scene_loads(scene), "solutions": [controls.state_at(lam, ld, g, mat, q) for lam in roots],
               "curve": curve}
        if controls.stepped_value(ld) == 0.0:  # the stepped load left at zero: the path's start, not a load asked
            out["note"] = stepped_at_zero_note(scene)
    if ld.breakdown is not None:
        out["failure"] = failures(scene)
    return out


def stepped_at_zero_note(scene: Scene) -> str:
    """What the `fundamental` solutions are when the scene leaves its stepped load at zero: where the loading path
    starts (the stepped load is swept along `curve`, not held at a value)."""
    ld = scene.loading
    names = {"P": "P̄", "V": "V̄", "Q": "Q̄", "gas": "n̄", "volume": "v̄_cav"}
    name = names.get(ld.control, ld.control)
    held = ", ".join(f"{names.get(k, k)} = {v:g}" for k, v in scene_loads(scene).items() if k != ld.control)
    return (f"{name} is the stepped load of this path (control {ld.control}) and the scene leaves it at 0: these "
            f"solutions are where the path starts; the loading curve at {held or 'no held load'} is `curve` "
            f"(fundamental.csv); set "
            f"loading.{ld.control} (or loading.lambda_i) for the equilibria at "
            "another value")


def limit_points_answer(scene: Scene, snap: bool = True) -> dict:
    """The limit points of the loading curve, of the stepped load along λ_i at the held one (`controls.limit_points`:
    P̄ at fixed V̄, V̄ at fixed P̄, ...; the snap-through), and the snap from the first maximum (`snap`: a root
    search past the next limit point, as dear as the limit points; False for a reader of the limit points alone);
    with a breakdown field, the failure of each side's path."""
    g, mat, ld, q = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    points = controls.limit_points(ld, g, mat, ld.lambda_range, q)
    out = {"control": ld.control, "limit_points": points}
    first_max = next((p for p in points if p["kind"] == "maximum"), None)
    if snap and first_max is not None:
        out["snap"] = snap_target_answer(scene, first_max)
    if not points:
        lo, hi = stretch_window(scene)
        held = ", ".join(f"{k} = {v:g}" for k, v in scene_loads(scene).items() if k != ld.control)
        curve = loading_curve_answer(scene)[ld.control]
        if not np.any(np.isfinite(np.asarray(curve, float))):
            out["reason"] = (f"no state of λ_i in ({lo:.6g}, {hi:.6g}) is held by a real {ld.control} at {held}: the "
                             "held load is beyond what this balloon can carry on this path")
        else:
            out["reason"] = (f"the stepped load {ld.control} is monotone in λ_i on ({lo:.6g}, {hi:.6g}) at {held} "
                             "(where a real load holds the stretch): this balloon loads without a snap-through there")
    if ld.breakdown is not None:
        out["failure"] = failures(scene)
    return out


def snap_target_answer(scene: Scene, peak: dict) -> dict:
    """The snap-through from the first maximum of the control load: the stiffened equilibrium at the same loads that
    the balloon jumps to (`controls.snap_target`), {"from", "to", "load"}; "to" is None if the curve never
    regains that load within the stretch range."""
    g, mat, ld, q = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    target = controls.snap_target(peak["lambda_i"], ld, g, mat, n=q)
    out = {"from": peak["lambda_i"], "to": target, "load": peak[ld.control]}
    if target is None:
        hi = stretch_window(scene)[1]
        out["reason"] = (f"past its minimum the loading curve does not come back up to {ld.control} = "
                         f"{peak[ld.control]:.6g} before λ_i = {hi:.6g}, the end of the stretch window (the Gent "
                         "locking stretch, or loading.lambda_range): no stiffened state carries that load there")
    return out


# --- linear stability -----------------------------------------------------------------------------------
def stability_parts(scene: Scene, side: str) -> dict:
    """What the stability answer on one side depends on (not the breakdown field: `stability` cuts the answer)."""
    ld = scene.loading
    path = {"control": ld.control, "fixed": ld.fixed, "side": side, "lambda_range": ld.lambda_range}
    if not controls.is_paper_control(ld):
        path.update(mechanical=ld.mechanical, electrical=ld.electrical, reservoir=ld.reservoir)
    return {"geometry": scene.part("geometry")["geometry"], "material": scene.part("material")["material"],
            "path": path, "stability": scene.part("stability")["stability"],
            "quadrature": scene.numerics.quadrature_points}


def _point(p) -> dict | None:
    if p is None:
        return None
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in p.to_dict().items()}


def _stability_batch(job) -> list[dict]:
    """The stability answers of one batch of (scene, side) of one kind of wall (a pool task); `job` is (items,
    label), a label asking for a progress line per mode (the ETA weighted by the cost of each mode, ∝ m)."""
    items, label = job
    st = items[0][0].stability
    paths = [controls.scene_path(scene, side) for scene, side in items]
    cost = lambda m: max(float(m), 2.0)
    bar = Progress(len(st.modes), label, work=sum(cost(m) for m in st.modes)) if label else None
    found = thresholds.thresholds(paths, st.modes, st.beyond, st.electrical, st.scan_points, st.xtol,
                                  st.steps_per_decay, progress=None if bar is None else
                                  (lambda m: bar.step(f"m={m}", cost(m))))
    if bar is not None:
        bar.__exit__()
    out = []
    for j, path in enumerate(paths):
        by_mode = [_point(stability.critical_point(path, m, float(found.table[j, k]))) for k, m in enumerate(st.modes)]
        first, in_modes = found.first[j], found.in_modes[j]
        surface = stability.surface_threshold(path, st.scan_points, st.xtol)
        answer = {"control": path.control, "fixed": path.fixed, "side": path.side, "start": path.start,
                  "end": path.end, "electrical": st.electrical, "modes": by_mode, "critical": _point(first),
                  "critical_in_modes": _point(in_modes),
                  # m -> ∞ (inner-face half-space); when the critical mode is the largest searched, modes beyond it
                  # come earlier, down to this limit
                  "critical_is_largest_mode": bool(first is not None and first.m == max(st.all_modes)),
                  "surface_limit": _point(surface) if surface.found else None}
        if first is None:
            answer["reason"] = (f"no mode of m = {min(st.all_modes)}..{max(st.all_modes)} bifurcates between "
                                f"λ_i = {path.start:.6g} and {path.end:.6g} on this path")
        out.append(answer)
    return out


def _batch_key(scene: Scene, side: str) -> str:
    """Scenes whose paths can share one vectorised impedance integration: one material and kind of wall, one
    control and side, the same stability settings."""
    parts = stability_parts(scene, side)
    parts.pop("geometry")
    parts["path"] = {k: v for k, v in parts["path"].items() if k != "fixed"}
    parts["layers"] = (scene.has_de_layer, scene.has_elastic_layer, scene.has_electric_field)
    return json.dumps(plain(parts), sort_keys=True)


def stability_answers(pairs: list[tuple[Scene, str]], store: Store, workers: int = 1, label: str = "stability",
                      quiet: bool = False) -> list[dict]:
    """The stability answers of (scene, side) pairs, read from the store or computed in batches (`workers`
    processes share them) and stored."""
    answers: dict[int, dict] = {}
    todo: dict[str, list[int]] = {}
    for k, (scene, side) in enumerate(pairs):
        found, value = store.get("stability", stability_parts(scene, side), label_of(scene, side))
        if found:
            answers[k] = value
        else:
            todo.setdefault(_batch_key(scene, side), []).append(k)
    jobs = []
    for members in todo.values():
        # interleaved chunks of at most 8 walls: thick and thin together, so that the workers finish together
        chunks = min(len(members), max(workers, math.ceil(len(members) / 8)))
        jobs += [members[c::chunks] for c in range(chunks)]
    def keep(j: int, batch: list[dict]) -> None:  # stored as each batch finishes: an interrupted run resumes
        for k, answer in zip(jobs[j], batch):
            scene, side = pairs[k]
            answers[k] = store.put("stability", stability_parts(scene, side), answer, label_of(scene, side))

    per_mode = f"{label} modes" if len(jobs) == 1 and not quiet else ""  # one batch: how far its modes have got
    pool.parallel_map(_stability_batch, [([pairs[k] for k in job], per_mode) for job in jobs], workers, label,
                      notes=[f"{len(job)} path(s)" for job in jobs], on_result=keep, quiet=quiet)
    return [answers[k] for k in range(len(pairs))]


def stability_answer(scene: Scene, store: Store | None = None, quiet: bool = False) -> dict:
    """{side: answer} on each side of the scene's loading (the keys of the `critical` command)."""
    store = store or Store(None)
    sides = scene.loading.sides
    answers = dict(zip(sides, stability_answers([(scene, s) for s in sides], store, quiet=quiet)))
    if scene.loading.breakdown is not None:
        answers = {side: ended_at_breakdown(scene, side, answer) for side, answer in answers.items()}
    return {side: explained(scene, answer) for side, answer in answers.items()}


def explained(scene: Scene, answer: dict) -> dict:
    """A stability answer with what it does not know said in words: `note` where the threshold is at the largest
    mode searched (higher modes may come first, down to `surface_limit`, the m -> ∞ half-space limit), and
    `electrical` None with `electrical_reason` where the scene has no electric field (the reading of the
    electrodes does not enter)."""
    out = dict(answer)
    st = scene.stability
    c, s = answer["critical"], answer.get("surface_limit")
    if answer.get("critical_is_largest_mode") and c is not None:
        top = max(st.all_modes)
        limit = (f"down to the surface (half-space, m → ∞) limit at λ_i = {s['lambda_i']:.6g}" if s is not None
                 else "the surface (m → ∞) limit was not found on this path")
        out["note"] = (f"the lowest threshold found, m = {c['m']} at λ_i = {c['lambda_i']:.6g}, is at the largest "
                       f"mode searched: modes above m = {top} may bifurcate earlier along the path, {limit}; widen "
                       f"the search ([stability] beyond = \"{top + 1}-{4 * top}\" or modes = \"1-{4 * top}\") to "
                       "find them")
    if not scene.has_electric_field:
        out["electrical"] = None
        out["electrical_reason"] = ("no electric field (no voltage or no DE layer): the electrodes' condition does "
                                    "not enter")
    return out


def ended_at_breakdown(scene: Scene, side: str, answer: dict) -> dict:
    """The stability answer of a path that ends where the field reaches Ē_B: its failure (`breakdown.failure`,
    with the first bifurcation of the whole path), the end moved to the breakdown, and the bifurcations beyond it
    no longer on the path (they stay in failure["bifurcation"] when the type says breakdown came first)."""
    g, mat, ld, q = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    path = controls.scene_path(scene, side)
    out = {**answer, "failure": breakdown.failure(path, ld, g, mat, answer["critical"], q)}
    end = breakdown.ended(path, ld, q).end
    beyond = lambda point: (point is not None and point["lambda_i"] is not None
                            and (point["lambda_i"] - end) * (path.end - path.start) > 0.0)
    out["end"] = end
    out["modes"] = [{k: (v if k == "m" else None) for k, v in p.items()} if beyond(p) else p for p in answer["modes"]]
    for key in ("critical", "critical_in_modes", "surface_limit"):
        out[key] = None if beyond(answer[key]) else answer[key]
    out["critical_is_largest_mode"] = answer["critical_is_largest_mode"] and out["critical"] is not None
    if answer["critical"] is not None and out["critical"] is None:
        out["reason"] = (f"the field reaches the breakdown field at λ_i = {end:.6g}, before the first bifurcation "
                         f"(m = {answer['critical']['m']} at λ_i = {answer['critical']['lambda_i']:.6g})")
    return out


def critical_of(scene: Scene, side: str, store: Store | None = None, quiet: bool = True) -> dict:
    """The threshold on one side ({m, lambda_i, P, V}); InputError if no mode searched bifurcates there."""
    answer = stability_answers([(scene, side)], store or Store(None), quiet=quiet)[0]
    if answer["critical"] is None:
        raise InputError(f"{label_of(scene, side)}: {answer['reason']}")
    return answer["critical"]


def critical_coating_answer(td: float, mu_ratio: float, P: float, electrical: str, store: Store | None = None,
                     gent: float | None = None, xtol: float = 1e-5) -> float | None:
    """The critical t^e_c of Fig. 7's phase diagram (`codim2.critical_coating`: where the largest m = 1
    bifurcation function along the voltage-controlled path at P̄ changes sign), through the store; None where the
    margin keeps one sign over the bracket (no critical coating)."""
    gent = PAPER_GENT if gent is None else gent
    parts = {"td": td, "mu_ratio": mu_ratio, "P": P, "electrical": electrical, "gent": gent, "xtol": xtol}
    return (store or Store(None)).memo("critical-coating", parts, lambda: codim2.critical_coating(
        td, mu_ratio, P, electrical, gent=gent, xtol=xtol), f"td{td:g}-mu{mu_ratio:g}-P{P:g}-{electrical}")


# --- finite elements --------------------------------------------------------------------------------------
def fem_answer(scene: Scene, store: Store | None = None, log=None, xdmf: str | None = None,
               fields: str | None = None) -> dict:
    """{side: answer} of the finite-element detection (the keys of the `detect` command): the axisymmetric model
    or, with `fem.model = "3d"`, the whole shell (`reproduction.fem.detection`); with a `fields` folder (and
    `fem.fields` not false) the detection's fields for ParaView are written there (`studies.fields`)."""
    from reproduction.fem import detection
    from reproduction.studies import fields as field_files

    store = store or Store(None)
    out = detection.detections(scene, store, log=log, xdmf=xdmf)
    if field_files.wanted(scene, fields) and store.root is not None:
        index = {side: field_files.detection_fields(scene, side, answer, store, fields) for side, answer in out.items()}
        for side, entries in index.items():
            out[side]["fields"] = field_files.listed(entries)
        field_files.write_index(fields, {"fem": index})
    return out


def which_branch_answer(scene: Scene, store: Store | None = None, log=None, fields: str | None = None) -> dict:
    """{side: answer} of which branch the 3D balloon takes at its first threshold on each side
    (`studies.which_branch.which_branch`, the settings of `scene.which_branch`; the keys of the `which-branch`
    command), its axisymmetric comparison from the impedance threshold (`critical_of`).  Its threshold and each of
    its paths are kept as they finish (kind `which-branch-path`), so that a study stopped part way resumes where
    it stopped; with `fem.fields` not false the last state of each path too (kind `which-branch-end`), and with a
    `fields` folder the shell's mesh and each path's end are written there (`studies.fields`)."""
    from reproduction.fem import detection
    from reproduction.studies import fields as field_files
    from reproduction.studies import which_branch

    store = store or Store(None)
    settings = scene.which_branch

    def item(side: str, name: str) -> tuple[dict, str]:
        parts = detection.parts(scene, side)
        keyed = {**parts, "run": name} if name == "threshold" else \
            {**parts, "imperfection": settings.imperfection, "A_end": settings.A_end, "run": name}
        return keyed, label_of(scene, side) + "-" + file_label(name)

    def answer(side: str) -> dict:
        def memo(name: str, compute):
            keyed, label = item(side, name)
            return store.memo("which-branch-path", keyed, compute, label)

        def end(name: str, compute):
            keyed, label = item(side, name)
            return store.array("which-branch-end", keyed, compute, label)

        keep = store.root is not None and scene.fem.fields is not False
        return which_branch.which_branch(scene, side, log=log, memo=memo, critical_of=critical_of,
                                         end=end if keep else None)

    def stored_end(side: str, name: str):
        keyed, label = item(side, name)
        path = store.path("which-branch-end", keyed, label)
        if path is None or not os.path.exists(f"{path}.npy"):
            return None
        return store.array("which-branch-end", keyed, lambda: None, label)

    out, index = {}, {}
    for side in scene.loading.sides:
        out[side] = store.memo("which-branch", {**detection.parts(scene, side), **scene.part("which_branch")},
                               lambda: answer(side), label_of(scene, side))
        if field_files.wanted(scene, fields) and store.root is not None:
            index[side] = field_files.which_branch_fields(scene, side, out[side],
                                                          lambda name, s=side: stored_end(s, name), fields)
            out[side]["fields"] = index[side]
    if index:
        field_files.write_index(fields, {"which_branch": index})
    return out


def file_label(name: str) -> str:
    """A path's name as a readable file-name part, its signs spelt out ("O(2)+" -> "O2plus", "seed 1" -> "seed1")."""
    return re.sub(r"\W", "", name.replace("+", "plus").replace("-", "minus"))


def postbuckling_answer(scene: Scene, store: Store | None = None, quiet: bool = False,
                        fields: str | None = None) -> dict:
    """{side: summary} of the post-buckling branches (the keys of the `postbuckling` command), from the impedance
    threshold of each side (`critical_of`); with a `fields` folder (and `fem.fields` not false) each branch's
    fields for ParaView are written there from the store (`studies.fields`), listed in the summary's `fields`."""
    from reproduction.studies import fields as field_files
    from reproduction.studies import postbuckling

    store, out, index = store or Store(None), {}, {}
    for side in scene.loading.sides:
        critical, runs = critical_of(scene, side, store, quiet), []
        out[side] = plain(postbuckling.follow(scene, side, critical, store, quiet=quiet, runs_out=runs))
        if field_files.wanted(scene, fields):
            pb = scene.postbuckling
            vector = (postbuckling.critical_mode(scene, side, critical, store)
                      if pb.shape == "eigenvector" and pb.method == "imperfect" else None)
            index[side] = field_files.branch_fields(scene, side, runs, fields, critical, vector)
            out[side]["fields"] = field_files.listed(index[side])
    if index:
        field_files.write_index(fields, {"postbuckling": index})
    return out


def branches(scene: Scene, side: str, store: Store | None = None, quiet: bool = True):
    """The post-buckling branch runs of one side (`studies.postbuckling.BranchRun`: label, sign, result, model), for
    the readers that draw or measure them."""
    from reproduction.studies import postbuckling

    store = store or Store(None)
    return postbuckling.branch_runs(scene, side, critical_of(scene, side, store), store, quiet=quiet)


# --- the whole scene --------------------------------------------------------------------------------------
def _silent(message: str) -> None:
    """The finite elements' progress lines of a quiet run: dropped."""


def run(scene: Scene, store: Store | None = None, log=None, quiet: bool = False, xdmf: str | None = None,
        fields: str | None = None) -> dict:
    """{ask: answer} for every ask of the scene, plus "physics"; `fields`: the folder the FE asks write their
    fields into (`<out>/fields`, for ParaView; none without it); `quiet`: no progress lines, the finite elements'
    included (`log`, if given, still receives theirs)."""
    store = store or Store(None)
    if quiet and log is None:
        log = _silent
    probe_output("the results store", store.root)  # every output writable before any work (one line otherwise)
    probe_output("xdmf", xdmf, folder=False)
    probe_output("fields", fields if scene.needs_finite_elements and scene.fem.fields is not False else None)
    out: dict[str, Any] = {}
    for ask in scene.asks:
        start = time.perf_counter()
        if ask == "fundamental":
            out[ask] = plain(fundamental_answer(scene))
        elif ask == "limit_points":
            out[ask] = plain(limit_points_answer(scene))
        elif ask == "stability":
            out[ask] = stability_answer(scene, store, quiet)
        elif ask == "fem":
            out[ask] = fem_answer(scene, store, log=log, xdmf=xdmf, fields=fields)
        elif ask == "postbuckling":
            out[ask] = postbuckling_answer(scene, store, quiet=quiet, fields=fields)
        elif ask == "which_branch":
            out[ask] = which_branch_answer(scene, store, log=log, fields=fields)
        elif ask == "trace":
            out[ask] = boundary_asks.trace_answer(scene, store, quiet)
        elif ask == "design":
            out[ask] = boundary_asks.design_answer(scene, store)
        elif ask == "history":
            fem_part = ("fem",) if scene.material.viscous.solver == "fem" else ()
            out[ask] = store.memo("history", scene.part("geometry", "material", "loading", "stability", *fem_part),
                                  lambda: plain(history_ask.history_answer(scene, quiet)))
        seconds = time.perf_counter() - start
        if not quiet and seconds > 1.0:
            log_progress(f"{scene.name or label_of(scene)}: {ask} in {seconds:.1f} s")
    out["physics"] = physics_answer(scene)
    return out


def run_many(scenes: Iterable[Scene], store: Store | None = None, workers: int | None = None,
             label: str = "scenes", quiet: bool = False) -> list[dict]:
    """`run` for each scene, the stability searches of all of them batched over `workers` processes (both
    cores by default); the finite-element asks run one after the other in this process."""
    scenes = list(scenes)
    store = store or Store(None)
    workers = workers or min(2, os.cpu_count() or 1)
    pairs = [(s, side) for s in scenes if "stability" in s.asks or "postbuckling" in s.asks for side in s.loading.sides]
    if pairs:
        stability_answers(pairs, store, workers, f"{label} stability", quiet)
    return [run(s, store, quiet=quiet) for s in scenes]


def printable(answers: dict) -> dict:
    """The answers without their bulky columns (`BULKY`), for the terminal."""
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if not (k in BULKY and isinstance(v, (list, dict)))}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x
    return strip(answers)
