"""The finite-element detection of a scene's bifurcations (Section 5), kept in the results store.

The axisymmetric model's (`axisymmetric.detect`) or, with `fem.model = "3d"`, the whole shell's (`shell.detect`,
with the multiplicity and the degree m of each crossing), under the key `parts` of what it reads from the scene.
"""

from __future__ import annotations

from pathlib import Path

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
            "fem": scene.part("fem")["fem"]}


def kind(scene) -> str:
    """The store kind of the scene's detection: "fem3d" for the 3D model, else "fem"."""
    return "fem3d" if scene.fem.model == "3d" else "fem"


def stored(scene, side: str, store: Store) -> bool:
    """Whether the store holds the detection of one side."""
    path = store.path(kind(scene), parts(scene, side), label_of(scene, side))
    return path is not None and Path(f"{path}.json").exists()


def detections(scene, store: Store, log=None, xdmf: str | None = None) -> dict:
    """{side: answer} of the detection on each side of the scene, read from the store or computed into it; with
    `xdmf` (an output file, a side effect the store cannot replay) always computed."""
    detect = DETECTORS[kind(scene)]
    out = {}
    for side in scene.loading.sides:
        if xdmf is not None:
            out[side] = plain(detect.detect(scene, side, log=log, xdmf=xdmf))
        else:
            out[side] = store.memo(kind(scene), parts(scene, side), lambda s=side: detect.detect(scene, s, log=log),
                                   label_of(scene, side))
    return out
