"""The trace and design asks: phase boundaries traced over a scene parameter, and the design of one parameter that
just suppresses an instability (Section 4.2, Figs. 4, 6, 7), through the results store.

* "trace" (`scene.trace`): on one side of the loading path (`Scene.trace_side`), each curve of `trace.curves`
  traced over the range of `trace.over` (`reproduction.boundaries.trace`):

  - "marginal": `trace.marginal` over the scene's modes (`stability.modes`, `stability.beyond` searched at the
    checks): its keys are the answer's own (envelope, switches with the parameter's value and the `from` and `to`
    modes, jumps, turns, beyond_first, curves, checks, ...);
  - "folds": `trace.limit_curves`, the limit points of the loading curve, under "folds";
  - "turn": `trace.turn_curve`, where two roots of mode `trace.mode` meet, located within the range of `over` and
    traced along `trace.along`, under "turn".

  Each curve is one item of kind "trace", keyed on the scene's geometry, material, loading, stability and numerics,
  the side and the settings that curve reads; the answer also holds "parameter", "range" and "side".
* "design" (`scene.design`): `reproduction.boundaries.design.design`, one item of kind "design" keyed on the same
  parts and the design settings.
"""

from __future__ import annotations

from reproduction.boundaries import design as designs
from reproduction.boundaries import trace as traces
from reproduction.progress import Progress
from reproduction.scene import Scene
from reproduction.store import Store, label_of, plain

#: The scene parts every traced curve and every design reads.
READS = ("geometry", "material", "loading", "stability", "numerics")
#: The [trace] settings each curve reads (besides `over`).
CURVE_SETTINGS = {"marginal": ("at", "checks", "follow_beyond"), "folds": ("at", "checks"),
                  "turn": ("at", "along", "mode")}


def curve_parts(scene: Scene, curve: str) -> dict:
    """What one traced curve depends on."""
    settings = scene.part("trace")["trace"]
    return {"curve": curve, **scene.part(*READS), "side": scene.trace_side, "over": settings["over"],
            **{k: settings[k] for k in CURVE_SETTINGS[curve]}}


def traced_curve(scene: Scene, curve: str, progress=None) -> dict:
    """One curve of the trace ask, computed (plain data)."""
    tr, side = scene.trace, scene.trace_side
    name, a, b = tr.span
    if curve == "marginal":
        return plain(traces.marginal(scene, side, name, a, b, at=tr.at, checks=tr.checks,
                                     follow_beyond=tr.follow_beyond, progress=progress))
    if curve == "folds":
        return plain(traces.limit_curves(scene, side, name, a, b, at=tr.at, checks=tr.checks))
    q, qa, qb = tr.along_span
    return plain(traces.turn_curve(scene, side, name, tr.mode, q, qa, qb, (a, b), at=tr.at))


def trace_answer(scene: Scene, store: Store | None = None, quiet: bool = True) -> dict:
    """The trace ask's answer (module docstring): each curve read from the store or computed and kept."""
    store = store or Store(None)
    tr, side = scene.trace, scene.trace_side
    name, a, b = tr.span
    traces.Family(scene, side, name).check(a, b)              # a range outside the parameter's: refused at once
    out = {"parameter": name, "range": [a, b], "side": side}
    label = f"{label_of(scene, side)}-{name}"
    for curve in tr.curves:
        def compute(curve=curve):
            if curve != "marginal" or quiet:
                return traced_curve(scene, curve)
            with Progress(tr.checks - 1, f"trace {traces.PARAMETERS[name]}") as bar:
                return traced_curve(scene, curve, bar.step)

        value = store.memo("trace", curve_parts(scene, curve), compute, f"{curve}-{label}")
        if curve == "marginal":
            out.update({k: v for k, v in value.items() if k not in out})
        else:
            out[curve] = value
    return out


def design_parts(scene: Scene) -> dict:
    return {**scene.part(*READS), **scene.part("design")}


def design_answer(scene: Scene, store: Store | None = None) -> dict:
    """The design ask's answer: the boundary value (`value`), its mode, stretch and loads, which side is suppressed
    and the sensitivities to every other parameter (`reproduction.boundaries.design.design`), through the store."""
    d = scene.design
    return (store or Store(None)).memo(
        "design", design_parts(scene), lambda: plain(designs.design(scene, d.suppress, d.vary, bounds=d.range)),
        f"{d.suppress}-{d.vary}-{label_of(scene)}")
