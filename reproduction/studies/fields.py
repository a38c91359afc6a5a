"""The fields of the finite-element asks, written into `<out>/fields/` for ParaView (`reproduction.fem.fields`),
from the store, so that a rerun writes the same files.

Per side of the `fem` ask: `<label>-fem.xdmf`, the detection's fundamental path (its states and critical modes kept
in the store with it, `fem.detection.field_items`) with the mode of each located bifurcation, and
`<label>-fem-revolved.xdmf` (the 3D model: `<label>-fem3d.xdmf` on its own mesh).

Per post-buckling branch: `<label>-<branch>.xdmf`, the time series of its states (u, phi, the stretches, the layer
tag) with the critical mode at each event of the branch (a fold or bifurcation flagged by the continuation: the
eigenvector of the tangent nearest zero there) and, with the eigenvector shape, the imperfection's critical mode at
the threshold; and `<label>-<branch>-revolved.xdmf`, the balloon's faces swept around the axis.

Per path of the `which_branch` ask: `<label>-which-branch-<path>.xdmf` (`<path>` as in the store's file names:
"O2minus", "seed1"), the 3D shell's own quadratic mesh moved by the path's imperfection and, as one time step at
the path's last load P̄, the displacement (and potential) of the path's end, kept in the store beside the path
(kind `which-branch-end`).  The paths' points themselves are rows (P̄, A, a, the pattern), not states: only each
end is kept (docs/fem3d.md).

`fields.json` in the folder lists the files and what their time values are.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from reproduction.fem import detection, fields
from reproduction.fem.axisymmetric import imperfections
from reproduction.fem.axisymmetric.problem import model_for
from reproduction.fem.shell.problem import model_for as shell_model_for
from reproduction.files import atomic_write
from reproduction.log import get
from reproduction.store import Store, label_of
from reproduction.studies import which_branch as branches3d

__all__ = ["wanted", "listed", "branch_fields", "detection_fields", "which_branch_fields", "path_file_label",
           "write_index"]

LOG = get(__name__)


def wanted(scene, folder) -> bool:
    """Whether the scene's FE asks write fields into `folder` (a folder given, and `fem.fields` not false)."""
    return folder is not None and scene.fem.fields is not False


def listed(entries: list[dict]) -> list[dict]:
    """The written files as an answer lists them: each entry without its loads (those are in `fields.json`)."""
    return [{k: v for k, v in e.items() if k != "loads"} for e in entries]


def _events(problem, branch, V: float) -> list[tuple[int, np.ndarray]]:
    """[(point index, eigenvector nearest zero)] at the points the continuation flagged (fold, bifurcation), under
    the voltage V̄ of the branch; each signed so that its largest entry is positive."""
    out = []
    for i, point in enumerate(branch):
        if point.data.get("event") in ("fold", "bifurcation"):
            problem.model.set_loads(V=float(point.data.get("V", V)))
            spectrum = problem.spectrum(branch.state(i), point.p)
            if spectrum.pairs:
                vector = np.asarray(min(spectrum.pairs, key=lambda q: abs(q.value)).vector)
                out.append((i, vector * np.sign(vector[np.argmax(np.abs(vector))])))
    return out


def branch_fields(scene, side: str, runs, folder: str | Path, critical: dict | None = None,
                  critical_vector=None) -> list[dict]:
    """Write the fields of the post-buckling branch runs (`studies.postbuckling.BranchRun`) of one side into
    `folder`; returns per branch {branch, points, time, series, revolved} (file names relative to `folder`).
    `critical` ({m, P, ...}) and `critical_vector` (the FE eigenvector at the threshold): the imperfection's
    mode, written at P̄_c when the time values are the loads."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for run in runs:
        branch, problem = run.result.branch, run.problem
        t, meaning = fields.times([pt.p for pt in branch])
        states = [(t[i], branch.state(i)) for i in range(len(branch))]
        modes = [(t[i], vector) for i, vector in _events(problem, branch, scene.loading.V)]
        if critical_vector is not None and meaning == "load":
            modes.insert(0, (float(critical["P"]), critical_vector))
        name = f"{label_of(scene, side)}-{run.label}"
        loads = [float(pt.p) for pt in branch]
        series = fields.write_series(problem.model, folder / f"{name}.xdmf", states, modes,
                                     loads=None if meaning == "load" else loads,
                                     voltages=[float(pt.data.get("V", scene.loading.V)) for pt in branch])
        entry = {"branch": run.label, "points": len(states), "time": meaning, "modes": len(modes),
                 "series": Path(series).name, "loads": loads}
        if problem.model.comm.size == 1:  # the revolved surface is written by serial runs
            entry["revolved"] = Path(fields.write_revolved(problem.model, folder / f"{name}-revolved.xdmf", states,
                                                           loads=loads)).name
        out.append(entry)
    return out


def detection_fields(scene, side: str, answer: dict, store: Store, folder: str | Path) -> list[dict]:
    """Write the fields of the `fem` ask's detection on one side into `folder` from the store (its states and
    modes); returns [{branch, points, time, modes, series, revolved, loads}] (empty, with a warning, when the store
    has no states for it: a detection computed with `fem.fields = false`).  The 3D model writes its own quadratic
    mesh (P2 fields on its nodes, no revolved file) and, at each crossing, the first vector of its kernel."""
    arrays = {}
    for name, (item, keyed, label) in detection.field_items(scene, side).items():
        path = store.path(item, keyed, label)
        if path is None or not Path(f"{path}.npy").exists():
            stored = store.path(detection.store_kind(scene), keyed, label)
            LOG.warning(f"{label}: the fields of the fem ask are not written: its stored detection was computed "
                        f"without its states (fem.fields = false, or under MPI); delete {stored}.json to compute it "
                        "again with them")
            return []
        arrays[name] = store.array(item, keyed, lambda: None, label)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    control, points = scene.loading.control, answer["points"]
    loads = [float(pt[control] if control in pt else pt["lambda_bar"]) for pt in points]
    t, meaning = fields.times(loads)
    stretch = np.array([pt["lambda_bar"] for pt in points])
    mode_times = [float(b[control]) if meaning == "load" and control in b else
                  float(t[np.argmin(np.abs(stretch - b["lambda_i"]))]) for b in answer["bifurcations"]]
    shell = detection.store_kind(scene) == "fem3d"
    model = shell_model_for(scene) if shell else model_for(scene)
    states = list(zip(t, arrays["states"]))
    name = f"{label_of(scene, side)}-{'fem3d' if shell else 'fem'}"
    series = fields.write_series(model, folder / f"{name}.xdmf", states, list(zip(mode_times, arrays["modes"])),
                                 degree=2 if shell else 1, loads=None if meaning == "load" else loads,
                                 voltages=[float(pt["V"]) for pt in points] if model.has_potential else None)
    entry = {"branch": "fundamental", "points": len(states), "time": meaning, "modes": len(arrays["modes"]),
             "series": Path(series).name, "loads": loads}
    if not shell:  # the 3D model's own mesh is the balloon
        entry["revolved"] = Path(fields.write_revolved(model, folder / f"{name}-revolved.xdmf", states,
                                                       loads=loads)).name
    return [entry]


def path_file_label(name: str) -> str:
    """A which-branch path's name as a file-name part, its signs spelt out ("O(2)+" -> "O2plus", "seed 1" ->
    "seed1"; the store's spelling)."""
    return re.sub(r"\W", "", name.replace("+", "plus").replace("-", "minus"))


def which_branch_fields(scene, side: str, answer: dict, ends, folder: str | Path) -> list[dict]:
    """Write the end of each path of the `which_branch` answer on one side into `folder`: per path the 3D shell's
    mesh moved by its imperfection (amplitude `answer["imperfection"]` times f of the path, as the study moved it,
    `studies.which_branch.imperfections_of`) with the displacement of the path's last state at its last load P̄.
    `ends(name)` gives a path's kept last state (None when the store has none: that path is left out, with a
    warning).  Returns [{branch, points, time, P, A, series}] (file names relative to `folder`)."""
    seeds = scene.which_branch.seeds
    labels = list(answer["typed"]) + [f"seed {seed}" for seed in seeds[:len(answer["random"])]]
    paths = {**answer["typed"], **dict(zip(labels[len(answer["typed"]):], answer["random"]))}
    coefficients = dict(branches3d.imperfections_of(int(answer["m"]), tuple(answer["typed"]), seeds))
    states = {label: ends(label) for label in labels}
    missing = [label for label, state in states.items() if state is None]
    if missing:
        LOG.warning(f"{label_of(scene, side)}: which_branch: the ends of the paths {', '.join(missing)} are not "
                    "kept in the store (computed with fem.fields = false, or under MPI): their fields are not written")
    if len(missing) == len(labels):
        return []
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    model = shell_model_for(scene)
    nodes = model.msh.geometry.x.copy()
    out = []
    for label in labels:
        if states[label] is None:
            continue
        last = paths[label]["rows"][-1]
        name = f"{label_of(scene, side)}-which-branch-{path_file_label(label)}.xdmf"
        branches3d.moved(model, lambda c=coefficients[label]: imperfections.harmonic(model.msh, c,
                                                                                     answer["imperfection"]))
        try:
            fields.write_series(model, folder / name, [(float(last["P"]), states[label])], degree=2,
                                voltages=[float(last.get("V", scene.loading.V))] if model.has_potential else None)
        finally:
            branches3d.moved(model, lambda: np.copyto(model.msh.geometry.x, nodes))
        out.append({"branch": label, "points": 1, "time": "load", "P": float(last["P"]), "A": float(last["A"]),
                    "series": name})
    return out


def write_index(folder: str | Path, entries: dict) -> Path:
    """`fields.json` in `folder`: {ask: {side: [files]}} (the asks already listed there kept) and what the time
    values are."""
    path = Path(folder) / "fields.json"
    files = {}
    if path.exists():
        try:
            files = json.loads(path.read_text(encoding="utf-8")).get("files", {})
        except (OSError, ValueError, AttributeError):
            files = {}
    doc = {"time": "the load (P̄ or V̄) where it changes monotonically along a branch, else the point index "
                   "(the loads are listed per branch)", "files": {**files, **entries}}

    def write(tmp: str) -> None:
        Path(tmp).write_text(json.dumps(doc, indent=1), encoding="utf-8")

    atomic_write(path, write)
    return path
