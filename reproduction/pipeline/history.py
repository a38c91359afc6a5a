"""The history ask: the viscoelastic balloon along the scene's load history (docs/viscoelastic.md).

The answer holds the time series (`series`: t, λ_i, λ_o, P̄, V̄, Q̄, ξ of each branch at the faces of its layer, the
dissipated energy; written to `history.csv`), the events met along it (snap-through, breakdown, the first
bifurcation of each watched mode, locking), the step counts and the settings that ran.  With
`[material.viscous] solver = "fem"` the axisymmetric finite elements of `[fem]` (mesh, K/mu) integrate it instead
(`reproduction.fem.axisymmetric.viscous_history`, imported only then): the series has t, λ_i (the mean inner
stretch), λ_o, P̄, V̄, the dissipated energy and the eigenvalue of the instantaneous tangent of each watched mode
(m = 0 always).
"""

from __future__ import annotations

from reproduction.physics import history, viscous
from reproduction.scene import Scene
from reproduction.scene.viscous import PRESETS

__all__ = ["history_answer", "model_of"]


def model_of(scene: Scene) -> viscous.Viscoelastic:
    """The branches of the scene's `[material.viscous]`."""
    vs = scene.material.viscous
    return viscous.Viscoelastic(de=vs.branches, coating=vs.coating_branches)


def _radial(scene: Scene, quiet: bool) -> dict:
    vs = scene.material.viscous
    watch = history.bifurcation_watch(vs.modes, scene.stability.electrical) if vs.modes else None
    result = history.integrate(scene.geometry, scene.material, model_of(scene), scene.loading,
                               history.load_history(scene.loading.history), tol=vs.tol, n=vs.quadrature,
                               progress=not quiet, bifurcation=watch)
    return {"result": result, "quadrature": vs.quadrature}


def _fem(scene: Scene, quiet: bool) -> dict:
    from reproduction.fem.axisymmetric import viscous_history

    vs = scene.material.viscous
    result = viscous_history.integrate(scene.geometry, scene.material, model_of(scene), scene.loading,
                                       history.load_history(scene.loading.history), tol=vs.tol,
                                       mesh=scene.fem.mesh, kappa=scene.fem.K, modes=(0, *vs.modes),
                                       progress=not quiet)
    return {"result": result, "mesh": scene.fem.mesh, "K": scene.fem.K, "dofs": result.dofs,
            "seconds": result.seconds}


def history_answer(scene: Scene, quiet: bool = True) -> dict:
    """{series, events, steps, rejected, tol, solver, ...} of the scene's history (`history.integrate`, or the
    finite-element `viscous_history.integrate` with `solver = "fem"`)."""
    vs = scene.material.viscous
    run = _fem(scene, quiet) if vs.solver == "fem" else _radial(scene, quiet)
    result = run.pop("result")
    series = {key: [float(x) for x in values] for key, values in result.table().items()}
    out = {"series": series, "events": [e.to_dict() for e in result.events], "steps": result.steps,
           "rejected": result.rejected, "tol": vs.tol, "solver": vs.solver, **run, "modes": list(vs.modes),
           "final": {key: values[-1] for key, values in series.items()}}
    if vs.preset is not None:
        preset = PRESETS[vs.preset]
        out["preset"] = {"name": vs.preset, "source": preset.source, "verified": preset.verified}
    if not result.events:
        out["note"] = "no event along the history"
    return out
