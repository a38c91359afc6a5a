"""The paper's scenes, by figure: the one registry that the figures draw, the claims read and the archive reports.

Each constructor returns the scene of one case of the paper (Sections 4-5); `FIGURES[name](mesh)` lists the scenes a
figure computes, finite-element scenes at the mesh density asked (coarse by default, `REPRODUCTION_MESH=paper` for
the authors' resolution).  A claim that needs a case builds it with the same constructor, so that it reads the
result the figure stored.  Where the paper does not give a parameter, the choice is stated here once.
"""

from __future__ import annotations

import numpy as np

from reproduction.physics import radial
from reproduction.scene import (
    MORE_MODES,
    PAPER_MODES,
    FemSettings,
    Geometry,
    Loading,
    Material,
    PostbucklingSettings,
    Scene,
    StabilitySettings,
    TraceSettings,
    span_text,
)
from reproduction.scene import sweep as scene_sweep

THRESHOLDS = StabilitySettings(modes=PAPER_MODES, beyond=MORE_MODES)
PAPER_SEARCH = StabilitySettings(modes=PAPER_MODES)
GENT = Material()
READINGS = ("grounded-interface", "passive-coating")

# --- Section 4.2.1: elastic monolayers (V̄ = 0, t^d = 1) --------------------------------------------------------
#: Fig. 3's thick, moderately thick and thin walls (the paper does not give them): t^e = 0.4 sits on the plateau of
#: Fig. 4, 0.6 in its m = 2 window, 0.9 at the thin end.
FIG3_WALLS = (0.4, 0.6, 0.9)


def elastic_monolayer(te: float, asks=("fundamental", "limit_points", "stability"), name: str = "") -> Scene:
    """A Gent elastic monolayer of radius ratio t^e under pressure alone, its compression threshold over modes
    1..11 and beyond up to 60 (Figs. 3-4)."""
    return Scene(Geometry(1.0, te), GENT, Loading(control="P", V=0.0, side="compression"), asks=tuple(asks),
                 stability=THRESHOLDS, name=name or f"elastic monolayer t^e={te:g}")


# --- Section 4.2.2: DE monolayers (t^e = 1) ----------------------------------------------------------------------
FIG5_TD, FIG5_VOLTAGES = 0.9, (0.1, 0.3)
FIG6_TD = tuple(np.round(np.linspace(0.30, 0.98, 18), 4).tolist())
FIG6_VOLTAGES = (0.1, 0.3)


def de_monolayer(td: float, V: float, side: str = "both", stability: StabilitySettings = THRESHOLDS,
                 asks=("fundamental", "limit_points", "stability"), name: str = "") -> Scene:
    """The DE monolayer t^e = 1 of radius ratio t^d under the fixed voltage V̄, loaded by the pressure (Figs. 5-6)."""
    return Scene(Geometry(td, 1.0), GENT, Loading(control="P", V=V, side=side), asks=tuple(asks),
                 stability=stability, name=name or f"DE monolayer t^d={td:g} V={V:g} {side}")


# --- Section 4.2.3: bilayers (t^d = 0.9, mu^e/mu^d = 10) -------------------------------------------------------------
BILAYER_TD, BILAYER_MU, BILAYER_V = 0.9, 10.0, 0.3
#: Fig. 7's balloons A (no coating), B and C.
FIG7_BALLOONS = {"A": 1.0, "B": 0.95, "C": 0.85}
FIG7_PRESSURES = (0.0, 0.06)
FIG7_LOG_MU = (-1.0, -0.5, 0.0, 0.5, 1.0)
FIG8_TE = (0.9, 0.95, 1.0)


def voltage_controlled_bilayer(te: float, P: float, electrical: str, mu_ratio: float = BILAYER_MU,
                               name: str = "") -> Scene:
    """A bilayer t^d = 0.9 inflated by the voltage at the fixed pressure P̄ (Fig. 7), the paper's modes 1..11."""
    return Scene(Geometry(BILAYER_TD, te), Material(mu_ratio=mu_ratio), Loading(control="V", P=P, side="extension"),
                 asks=("fundamental", "limit_points", "stability"),
                 stability=StabilitySettings(modes=PAPER_MODES, electrical=electrical),
                 name=name or f"bilayer t^e={te:g} P={P:g} {electrical}")


def pressure_controlled_bilayer(te: float, electrical: str = "grounded-interface", name: str = "") -> Scene:
    """A bilayer t^d = 0.9, mu^e/mu^d = 10 at V̄ = 0.3 loaded by the pressure (Fig. 8), modes 1..11 and beyond."""
    return Scene(Geometry(BILAYER_TD, te), Material(mu_ratio=BILAYER_MU), Loading(control="P", V=BILAYER_V),
                 asks=("fundamental", "limit_points", "stability"),
                 stability=StabilitySettings(modes=PAPER_MODES, beyond=MORE_MODES, electrical=electrical),
                 name=name or f"bilayer t^e={te:g} V=0.3 {electrical}")


# --- Section 5: finite elements (t^d = 0.9, mu^e/mu^d = 10, V̄ = 0.3) --------------------------------------------------
#: Section 5.3: "a perturbation of amplitude delta A = +-1e-5 R_o".
DELTA_A = 1e-5
#: The -delta A limit points of t^e = 0.9 fitted by Koiter's law (the zero-imperfection threshold of the model).
KOITER_DELTAS = (3e-6, 5e-6, 1e-5, 2e-5, 4e-5)
KOITER_A_MAX = 0.02  # the imperfect limit points lie at A < 0.01 for delta A <= 1e-4
#: The -delta A branch of t^e = 0.9 is followed until its poles touch (Section 5.3: "the two poles collapse until we
#: reach the self-contacting configuration"); the others to A = 0.3.
POLE_CONTACT_A_MAX = 1.0
#: "t^e = 0.95 does not neck": its perfect fundamental branch in extension, followed by the detection this far.
COATED_EXTENSION_LAMBDA = 1.9


def postbuckling_scene(te: float, side: str = "compression", mesh: str = "coarse", signs: str = "both",
                       delta_A: float = DELTA_A, A_max: float = 0.3, name: str = "", **changes) -> Scene:
    """The post-buckling case of Section 5.3 for t^e on one side: the mesh moved by delta A times the critical mode,
    then P̄ followed by pseudo-arclength (`changes`: other PostbucklingSettings fields)."""
    settings = PostbucklingSettings(delta_A=delta_A, signs=signs, A_max=A_max, **changes)
    return Scene(Geometry(BILAYER_TD, te), Material(mu_ratio=BILAYER_MU), Loading(control="P", V=BILAYER_V, side=side),
                 asks=("postbuckling",), stability=THRESHOLDS, fem=FemSettings(mesh=mesh), postbuckling=settings,
                 name=name or f"post-buckling t^e={te:g} {side} {signs}dA={delta_A:g} {mesh}")


def compression_branches(te: float, mesh: str) -> list[Scene]:
    """Both branches of a compression case (Fig. 9): t^e = 0.9's -delta A one followed to the pole contact."""
    if te == 0.9:
        return [postbuckling_scene(te, mesh=mesh, signs="+"),
                postbuckling_scene(te, mesh=mesh, signs="-", A_max=POLE_CONTACT_A_MAX)]
    return [postbuckling_scene(te, mesh=mesh)]


def koiter_scenes(mesh: str) -> list[Scene]:
    return [postbuckling_scene(0.9, mesh=mesh, signs="-", delta_A=d, A_max=KOITER_A_MAX,
                               name=f"Koiter t^e=0.9 -dA={d:g} {mesh}") for d in KOITER_DELTAS]


def coated_extension(mesh: str) -> Scene:
    """t^e = 0.95 in extension on the perfect mesh: the finite-element detection up to λ_i = 1.9 (Fig. 12)."""
    return Scene(Geometry(BILAYER_TD, 0.95), Material(mu_ratio=BILAYER_MU),
                 Loading(control="P", V=BILAYER_V, side="extension", lambda_range=(0.5, COATED_EXTENSION_LAMBDA)),
                 asks=("fem",), fem=FemSettings(mesh=mesh), name=f"t^e=0.95 extension, perfect mesh {mesh}")


# --- traced phase boundaries (reproduction.boundaries.trace): Figs. 4, 6, 7 -------------------------------------------
#: The walls where the claims read Fig. 4 and Fig. 6 by fresh searches (Fig. 4 also draws them on its traced curves).
FIG4_SAMPLES = (0.3, 0.36, 0.4, 0.44, 0.45, 0.46, 0.55, 0.6, 0.65, 0.69, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99)
FIG6_SAMPLES = (0.3, 0.5, 0.7, 0.9, 0.98)
FIG4_RANGE, FIG4_THIN = (0.3, 0.995), (0.9, 0.995)
FIG4_THIN_MODES = tuple(range(1, 41))
FIG6_RANGE = (FIG6_TD[0], FIG6_TD[-1])
FIG7_MU_RANGE = (10.0 ** FIG7_LOG_MU[0], 10.0 ** FIG7_LOG_MU[-1])
FIG7_TE_BRACKET = (0.9, 0.9995)


#: The thin walls on which Fig. 6 also searches modes 12..60 up to the snap target at V̄ = 0.1 (on the thick walls
#: t^d = 0.3, 0.5 that search takes minutes: the inflated wall is stiff and every mode needs many impedance steps).
FIG6_SNAP_BEYOND = (0.7, 0.9, 0.98)


def low_voltage_snap(td: float, stability: StabilitySettings = THRESHOLDS) -> Scene:
    """The DE monolayer at V̄ = 0.1 in extension cut at its snap target (modes 1..11, and 12..60 by default): "no
    bifurcation occurs during the snap-through process" (Sec. 4.2.2) is the absence of any threshold on it."""
    _, target = radial.snap_through(0.1, Geometry(td, 1.0), GENT)
    return de_monolayer(td, 0.1, "extension", stability).replace(
        loading={"lambda_range": (0.5, target)}, name=f"DE monolayer t^d={td:g} V=0.1 up to the snap target")


def _traced(scene: Scene, stability: dict | None = None, **settings) -> Scene:
    """The scene asking "trace" with these [trace] settings (and stability settings changed)."""
    return scene.replace(asks=("trace",), stability=stability or {}, trace=TraceSettings(**settings))


def traces(figure: str) -> dict:
    """{key: scene} of the traced computations of a figure: scenes that ask "trace" (`[trace]`, docs/scenes.md)."""
    if figure == "fig04":
        scene = elastic_monolayer(FIG4_RANGE[0], name="fig04 traced in t^e")
        return {"paper": _traced(scene, over=span_text("te", *FIG4_RANGE), curves=("marginal",), follow_beyond=False),
                "thin": _traced(scene, {"modes": FIG4_THIN_MODES, "beyond": tuple(range(41, 61))},
                                over=span_text("te", *FIG4_THIN), curves=("marginal",))}
    if figure == "fig06":
        out = {}
        for V in FIG6_VOLTAGES:
            scene = de_monolayer(FIG6_RANGE[0], V, name=f"fig06 V={V:g} traced in t^d")
            span = dict(over=span_text("td", *FIG6_RANGE), at=FIG6_TD)
            out[(V, "compression")] = _traced(scene, side="compression", curves=("marginal",), follow_beyond=False,
                                              **span)
            out[(V, "extension")] = _traced(scene, {"modes": (1,), "beyond": PAPER_MODES[1:]}, side="extension",
                                            curves=("marginal",), follow_beyond=False, checks=2, **span)
            out[(V, "snap")] = _traced(scene, side="extension", curves=("folds",), **span)
        return out
    if figure == "fig07":
        at = tuple(10.0 ** x for x in FIG7_LOG_MU) + (1.0,)
        return {P: _traced(voltage_controlled_bilayer(FIG7_TE_BRACKET[0], P, "passive-coating",
                                                      mu_ratio=FIG7_MU_RANGE[0],
                                                      name=f"fig07 t^e_c P={P:g} traced in mu^e/mu^d"),
                           over=span_text("te", *FIG7_TE_BRACKET), curves=("turn",),
                           along=span_text("mu_ratio", *FIG7_MU_RANGE), mode=1, at=at)
                for P in FIG7_PRESSURES}
    return {}

# --- beyond the paper, made by a sweep (`[sweep]`, reproduction.pipeline.sweep) --------------------------------------
#: The coated balloon of Fig. 7 at P̄ = 0.06 in the grounded-interface reading (the finite-element model's: an
#: electrode at r_m), its impedance thresholds over t^e x μ^e/μ^d, and the finite-element detections of a column.
SWEEP_TE = (0.85, 0.9, 0.95, 0.97, 0.99)
SWEEP_MU = (0.1, 1.0, 3.0, 10.0, 100.0)
SWEEP_FE_TE, SWEEP_FE_MU = (0.95, 0.97, 0.99), 1.0


def coated_sweep(fem: bool = False, mesh: str = "coarse") -> dict:
    """The sweep (scene data with its `[sweep]` table) of `beyond_sweep_coated`: the impedance thresholds (modes
    1..11) and limit points over `SWEEP_TE` x `SWEEP_MU`, or (`fem`) the finite-element detection on `mesh` over
    `SWEEP_FE_TE` at μ^e/μ^d = `SWEEP_FE_MU`."""
    scene = voltage_controlled_bilayer(SWEEP_TE[0], FIG7_PRESSURES[1], READINGS[0],
                                       name="beyond_sweep_coated" + (f" fem {mesh}" if fem else ""))
    if fem:
        scene = scene.replace(asks=("fem",), fem=FemSettings(mesh=mesh))
        return {**scene.to_dict(), "sweep": {"geometry.te": list(SWEEP_FE_TE), "material.mu_ratio": [SWEEP_FE_MU]}}
    scene = scene.replace(asks=("limit_points", "stability"))
    return {**scene.to_dict(), "sweep": {"geometry.te": list(SWEEP_TE), "material.mu_ratio": list(SWEEP_MU)}}


FIGURES = {
    "fig03": lambda mesh="coarse": [elastic_monolayer(te, name=f"fig03 t^e={te:g}") for te in FIG3_WALLS],
    "fig04": lambda mesh="coarse": [elastic_monolayer(te, asks=("stability",), name=f"fig04 t^e={te:g}")
                                    for te in FIG4_SAMPLES],
    "fig05": lambda mesh="coarse": [de_monolayer(FIG5_TD, V, name=f"fig05 V={V:g}") for V in FIG5_VOLTAGES],
    "fig07": lambda mesh="coarse": [voltage_controlled_bilayer(te, P, r, name=f"fig07 {b} P={P:g} {r}")
                                    for P in FIG7_PRESSURES for b, te in FIG7_BALLOONS.items() for r in READINGS],
    "fig08": lambda mesh="coarse": [pressure_controlled_bilayer(te, r, name=f"fig08 t^e={te:g} {r}")
                                    for te in FIG8_TE for r in READINGS],
    "fig09": lambda mesh="coarse": ([s for te in (0.9, 0.95, 1.0) for s in compression_branches(te, mesh)]
                                    + koiter_scenes(mesh)),
    "fig10": lambda mesh="coarse": compression_branches(0.9, mesh),
    "fig11": lambda mesh="coarse": [postbuckling_scene(0.95, mesh=mesh, signs="+")],
    "fig12": lambda mesh="coarse": [postbuckling_scene(1.0, "extension", mesh), coated_extension(mesh)],
    "fig13": lambda mesh="coarse": [postbuckling_scene(1.0, "extension", mesh, signs="+")],
    "beyond_sweep_coated": lambda mesh="coarse": [
        Scene.from_dict(scene_sweep.with_values(data, values))
        for data in (coated_sweep(), coated_sweep(True, mesh))
        for values in scene_sweep.sweep_of(data["sweep"]).values()],
}


def scenes(figure: str, mesh: str = "coarse") -> list[Scene]:
    """The scenes figure `figure` ("fig03" ... "fig13") computes."""
    return FIGURES[figure](mesh)
