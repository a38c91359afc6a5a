"""Electroactive dielectric-elastomer balloons: radially symmetric states, linear stability by the
surface impedance matrix method, and fully nonlinear finite elements (dolfinx, loaded on demand).

The Python route in three lines::

    import reproduction as rp
    scene = rp.Scene(rp.Geometry(td=0.9, te=0.95), rp.Material(mu_ratio=10.0),
                     rp.Loading(control="V", P=0.06, side="extension"), asks=("limit_points", "stability"))
    answers = rp.run(scene)          # {"limit_points": {...}, "stability": {"extension": {...}}, "physics": {...}}

A scene is made of parts (`Geometry`, `Material`, `Loading`) and settings, one per ask (`StabilitySettings` for
`Scene.stability`, `FemSettings` for `Scene.fem`, `PostbucklingSettings`, `WhichBranchSettings`, `TraceSettings`,
`DesignSettings`, and `Numerics`); every field is listed in docs/scenes.md.  `run` answers each ask of the scene
as plain data with the keys of results.json (`Answers` and the types below describe them).

Dimensionless units throughout, as in the paper: mu^d = 1, epsilon = 1, R_o = 1, so that P = P̄ and the
physical voltage across the DE layer is V = V̄ (R_m - R_i) sqrt(mu^d/epsilon) (docs/units.md).
"""

# first, before numpy and scipy load: a Ctrl-C meanwhile is one line and exit 130 (`reproduction.interrupt`)
from reproduction import interrupt  # noqa: F401

# isort: split
# no `from __future__ import annotations`: the answer types' NotRequired keys are read at class creation
import os
from typing import Any, Mapping, NotRequired, TypedDict

from reproduction import pipeline
from reproduction.errors import ConvergenceError, InputError
from reproduction.pipeline.sweep import run_sweep
from reproduction.scene import (
    DesignSettings,
    FemSettings,
    Geometry,
    Loading,
    Material,
    Numerics,
    PostbucklingSettings,
    Scene,
    StabilitySettings,
    TraceSettings,
    WhichBranchSettings,
)
from reproduction.store import Store, plain
from reproduction.version import __version__

__all__ = ["Geometry", "Material", "Loading", "Scene", "StabilitySettings", "FemSettings", "PostbucklingSettings",
           "WhichBranchSettings", "TraceSettings", "DesignSettings", "Numerics", "Store", "run", "run_sweep", "Answers",
           "State", "LimitPoint", "Snap", "Bifurcation", "FundamentalAnswer", "LimitPointsAnswer",
           "StabilityAnswer", "PhysicsAnswer", "InputError", "ConvergenceError", "__version__"]


# --- the answers: plain dicts with the keys of results.json (None where a number is not found) ---------------
class State(TypedDict):
    """A radially symmetric equilibrium (Section 2.2): the inner stretch λ_i = r_i/R_i, the loads P̄, V̄, the
    charge Q̄ on the inner electrode, the field Ē at the inner electrode, and the stretches λ_m = r_m/R_m and
    λ_o = r_o/R_o of the interface and the outer face (eqs. `stretch-relationship`, `boundary-condition`)."""

    lambda_i: float
    P: float
    V: float
    Q: float
    E: float
    lambda_m: float
    lambda_o: float


class LimitPoint(TypedDict):
    """A limit point of the loading curve, where the stepped load is extremal along λ_i (the snap-through): the
    inner stretch, the loads P̄, V̄, the charge Q̄ and the field Ē there (as in `State`), and `kind`, "maximum" or
    "minimum"."""

    lambda_i: float
    P: float
    V: float
    Q: float
    E: float
    kind: str


# "from" is a Python keyword: the functional form of TypedDict names it
Snap = TypedDict("Snap", {"from": float, "to": float | None, "load": float})
Snap.__doc__ = """The snap-through from the first maximum of the stepped load: from λ_i = `from` to the stiffened
equilibrium λ_i = `to` at the same loads (None: the curve never regains the load `load` within the stretch range)."""


class Bifurcation(TypedDict):
    """A bifurcation of mode m of the radial state (Section 3: the surface impedance matrix method, the first
    root along the loading path of eq. `bifurcation-equation`), at inner stretch λ_i and loads P̄, V̄; every
    value but m is None where mode m does not bifurcate on the path.  m = 0 in `surface_limit`: the m -> ∞ limit
    (the inner face as a half-space)."""

    m: int
    lambda_i: float | None
    P: float | None
    V: float | None


class FundamentalAnswer(TypedDict):
    """Ask "fundamental": the equilibria at the scene's loads and the loading curve.

    With `loading.lambda_i` set, the `State` keys of that state and `curve`; otherwise the scene's loads (`P` or
    `gas` or `volume`, and `V` or `Q`), `solutions` (every equilibrium at those loads, as `State`) and `curve`
    ({column: list}: `lambda_i`, the loads and Q, E along the stretch window; None where no real load holds λ_i);
    `note` when the scene leaves its stepped load at zero (the solutions are then where the path starts).
    With a breakdown field, `failure` ({side: how the path fails}).
    """

    P: NotRequired[float]
    V: NotRequired[float]
    Q: NotRequired[float]
    gas: NotRequired[float]
    volume: NotRequired[float]
    solutions: NotRequired[list[State]]
    curve: dict[str, list[float | None]]
    note: NotRequired[str]
    failure: NotRequired[dict[str, dict]]


class LimitPointsAnswer(TypedDict):
    """Ask "limit_points": the limit points of the stepped load `control` along λ_i at the held load, the
    snap-through from the first maximum (`snap`, if there is a maximum), and `reason` when there is none."""

    control: str
    limit_points: list[LimitPoint]
    snap: NotRequired[Snap]
    reason: NotRequired[str]
    failure: NotRequired[dict[str, dict]]


class StabilityAnswer(TypedDict):
    """Ask "stability", on one side ("compression" or "extension") of the loading path from λ_i = `start` to
    `end`: the first bifurcation of every mode searched (`modes`), the threshold (`critical`, the earliest of
    them, None with a `reason` if no mode bifurcates), the threshold among `stability.modes` alone
    (`critical_in_modes`), whether the critical mode is the largest searched (then modes beyond it may come
    earlier, down to `surface_limit`, and `note` says how to widen the search), the electrical reading (None,
    with `electrical_reason`, when the scene has no electric field), and, with a breakdown field, `failure`."""

    control: str
    fixed: float
    side: str
    start: float
    end: float
    electrical: str | None
    electrical_reason: NotRequired[str]
    modes: list[Bifurcation]
    critical: Bifurcation | None
    critical_in_modes: Bifurcation | None
    critical_is_largest_mode: bool
    surface_limit: Bifurcation | None
    reason: NotRequired[str]
    note: NotRequired[str]
    failure: NotRequired[dict]


class PhysicsAnswer(TypedDict):
    """Always answered: the layers present ("de", "elastic"), whether an electric field exists, whether finite
    elements ran, and the solvers the asks ran."""

    layers: list[str]
    electric_field: bool
    finite_elements: bool
    solvers: list[str]


class Answers(TypedDict, total=False):
    """What `run` returns: one entry per ask of the scene, plus "physics".

    "fundamental" (`FundamentalAnswer`), "limit_points" (`LimitPointsAnswer`), "stability" ({side:
    `StabilityAnswer`}), "physics" (`PhysicsAnswer`); the finite-element asks, by side: "fem" (the bifurcations
    and folds of the FE fundamental branch found by SLEPc, in the order met: `bifurcations`, `folds`, `first`,
    `status`, the mesh's `dofs`), "postbuckling" (the
    threshold `m`, `P_c`, `lambda_i_c`, the mesh's `dofs` and `branches`, one summary per branch), "which_branch"
    (the path of each imperfect 3D balloon and the pattern it ends in); the boundary asks: "trace" (the curves
    traced in `parameter` over `range`: `curves`, `envelope`, `switches`, `turns`, `folds`) and "design" (the
    `value` of the varied parameter `vary` at which `suppress` is suppressed, its mode, state and
    `sensitivities`).  docs/reproduction.md and docs/scenes.md describe every key.
    """

    fundamental: FundamentalAnswer
    limit_points: LimitPointsAnswer
    stability: dict[str, StabilityAnswer]
    fem: dict[str, dict]
    postbuckling: dict[str, dict]
    which_branch: dict[str, dict]
    trace: dict
    design: dict
    history: dict
    physics: PhysicsAnswer


# --- the one call ------------------------------------------------------------------------------------------
def run(scene: Scene | Mapping[str, Any] | str | os.PathLike, store: Store | str | os.PathLike | None = None,
        quiet: bool = True) -> Answers:
    """Compute every ask of a scene, and only the physics it has (`reproduction.pipeline.run`).

    The radial states solve the equilibrium of the bilayer (Section 2.2, eqs. `stretch-relationship`,
    `connection`, `boundary-condition`); the stability asks find, per mode m, the roots in λ_i of the bifurcation
    equation det[Z^e(r_m, r_o) - Z^d(r_m, r_i)] = 0 of the surface impedance matrices (Section 3, eq.
    `bifurcation-equation`); the finite-element asks run dolfinx (Section 5; imported only when asked).

    Args:
        scene: a `Scene`, a dict of its parts (`Scene.from_dict`: the layout of a scene file), or the path of a
            scene file (.toml or .json, docs/scenes.md).
        store: where results are kept and read back: a `Store`, a folder, or None (nothing is kept).
        quiet: no progress lines on stderr.

    Returns:
        `Answers`: {ask: answer} for each of `scene.asks`, plus "physics", with the keys of the results.json
        that `python -m reproduction run` writes; a number that is not found is None, with a "reason" beside it
        (never NaN).

    Raises:
        InputError: the scene is invalid or asks what cannot be computed (the message says what and why).
        ConvergenceError: a solver did not converge (the message carries its diagnostics).
    """
    if isinstance(scene, (str, os.PathLike)):
        scene = Scene.load(os.fspath(scene))
    elif isinstance(scene, Mapping):
        scene = Scene.from_dict(scene)
    elif not isinstance(scene, Scene):
        raise InputError(f"run: a Scene, a dict or a scene file is needed, not {type(scene).__name__}")
    if not isinstance(store, Store):
        store = Store(None if store is None else os.fspath(store))
    return plain(pipeline.run(scene, store, quiet=quiet))
