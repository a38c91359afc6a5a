"""The finite-element detection of a scene's bifurcations (Section 5), kept in the results store.

The axisymmetric model's (`axisymmetric.detect`) or, with `fem.model = "3d"`, the whole shell's (`shell.detect`,
with the multiplicity and the degree m of each crossing), under the key `parts` of what it reads from the scene.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mpi4py import MPI

from reproduction.fem import fields
from reproduction.fem.axisymmetric import detect as axisymmetric_detect
from reproduction.fem.shell import detect as shell_detect
from reproduction.store import Store, label_of, plain

#: The detection of each store kind.
DETECTORS = {"fem": axisymmetric_detect, "fem3d": shell_detect}


def parts(scene, side: str) -> dict:
    """What the detection on one side depends on: the walls, the materials, the path and `scene.fem` (also the
    key of the studies made of it, `which_branch`)."""
    ld = scene.loading
    return {"geometry": scene.part("geometry")["geometry"], "material": scene.part("material")["material"],
            "path": {"control": ld.control, "fixed": ld.fixed, "side": side, "lambda_range": ld.lambda_range,
                     **({"reservoir": ld.reservoir} if ld.control == "gas" else {})},
            "fem": {k: v for k, v in scene.part("fem")["fem"].items() if k != "fields"}}  # not what it computes


def store_kind(scene) -> str:
    """The store kind of the scene's detection: "fem3d" for the 3D model, else "fem"."""
    return "fem3d" if scene.fem.model == "3d" else "fem"


def stored(scene, side: str, store: Store) -> bool:
    """Whether the store holds the detection of one side."""
    path = store.path(store_kind(scene), parts(scene, side), label_of(scene, side))
    return path is not None and Path(f"{path}.json").exists()


def field_items(scene, side: str) -> dict:
    """{name: (store kind, parts, label)} of the arrays the fields of a detection are written from (its states and
    critical modes, `fields.detection_arrays`)."""
    prefix = "fem3d" if store_kind(scene) == "fem3d" else "fem"
    return {name: (f"{prefix}-{name}", parts(scene, side), label_of(scene, side)) for name in ("states", "modes")}


def _detect_keeping(scene, side: str, store: Store, log) -> dict:
    """The detection of one side; with a store, fields on (`fem.fields`) and the axisymmetric model, its states and
    critical modes kept in the store too (`field_items`), so that the fields are written from there."""
    detect = DETECTORS[store_kind(scene)]
    if store.root is None or scene.fem.fields is False or MPI.COMM_WORLD.size > 1:
        return detect.detect(scene, side, log=log)
    kept = {}
    if store_kind(scene) == "fem3d":
        found = shell_detect.run_detection(scene, side, log=log)
        answer, n = found.out, found.problem.model.n_owned
        kept["states"] = np.array([np.asarray(sample.x)[:n] for sample in found.samples])
        # the first vector of each crossing's (2m+1)-fold kernel, at the sample just past it
        kept["modes"] = np.array([np.asarray(after.spectrum.pairs[0].vector)[:n] for _, after in found.brackets]
                                 ).reshape(len(found.brackets), n)
    else:
        answer = detect.detect(scene, side, log=log, keep=lambda *path: kept.update(zip(
            ("states", "modes"), fields.detection_arrays(*path))))
    for name, (item, keyed, label) in field_items(scene, side).items():
        store.array(item, keyed, lambda name=name: kept[name], label)
    return answer


def detections(scene, store: Store, log=None, xdmf: str | None = None) -> dict:
    """{side: answer} of the detection on each side of the scene, read from the store or computed into it; with
    `xdmf` (an output file, a side effect the store cannot replay) always computed."""
    detect = DETECTORS[store_kind(scene)]
    out = {}
    for side in scene.loading.sides:
        if xdmf is not None:
            out[side] = plain(detect.detect(scene, side, log=log, xdmf=xdmf))
        else:
            out[side] = store.memo(store_kind(scene), parts(scene, side),
                                   lambda s=side: _detect_keeping(scene, s, store, log), label_of(scene, side))
    return out
