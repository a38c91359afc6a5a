"""How a scene is computed: the settings of linear stability, the finite elements, the post-buckling branches,
the 3D which-branch study, the traced boundaries and the design, and the radially symmetric solution."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from reproduction.errors import InputError
from reproduction.scene.checks import MAX_MODE, choice, integer, number, pair, parse_modes, positive, steps
from reproduction.scene.parts import COUNTED_CONTROLS
from reproduction.scene.schema import check_domain, check_parameter, quote

#: The paper searches m = 1..11; the project's default goes to 60 (the thin-shell end needs more).
PAPER_MODES = tuple(range(1, 12))
DEFAULT_MODES = tuple(range(1, 61))
#: The modes beyond the paper's 1..11 that the project checks (searched before the 1..11 threshold only).
MORE_MODES = tuple(range(12, 61))
# How the coating meets the electrode at r_m in the incremental problem (see docs/incremental.md).
ELECTRICAL_READINGS = ("grounded-interface", "passive-coating")
MESHES = ("coarse", "default", "paper")
FEM_MODELS = ("axisymmetric", "3d")
LINEAR_SOLVERS = ("direct", "iterative")
IMPERFECTION_SHAPES = ("eigenvector", "impedance", "legendre")
POSTBUCKLING_METHODS = ("imperfect", "switch")
SIGNS = ("both", "+", "-")


@dataclass(frozen=True)
class StabilitySettings:
    """Linear stability (Section 3) along each side of the loading path.

    `modes`: each is followed along the whole path (its first root is reported); `beyond`: further modes searched
    only before the threshold found with `modes` (they are reported if one comes first; the paper searches
    1..11 and the project checks up to 60 this way).  `xtol`: absolute tolerance of the roots in λ_i;
    `scan_points`: least number of grid points that bracket them; `steps_per_decay`: RK4 steps per unit of
    ``M |Δ ln r|`` of the impedance integration (docs/accuracy.md).
    """

    modes: tuple[int, ...] = DEFAULT_MODES
    beyond: tuple[int, ...] = ()
    electrical: str = "grounded-interface"
    xtol: float = 1e-10
    scan_points: int = 25
    steps_per_decay: float = 16.0

    def __post_init__(self) -> None:
        for name in ("modes", "beyond"):
            given = getattr(self, name)
            if isinstance(given, str):
                given = parse_modes(given)
            if len(given) > MAX_MODE:
                raise InputError(f"{name}: {len(given)} modes asked; at most {MAX_MODE} (m <= {MAX_MODE})")
            try:
                modes = tuple(integer("mode m", m, 1) for m in given)
            except InputError as err:
                raise InputError(f"{name}: {err} (m = 0 is the radially symmetric increment)") from None
            twice = sorted({m for m in modes if modes.count(m) > 1})
            if twice:
                raise InputError(f"{name}: mode m = {twice[0]} is given twice (each mode is searched once)")
            if modes and max(modes) > MAX_MODE:
                raise InputError(f"{name}: mode m = {max(modes)} is above {MAX_MODE}; beyond it the wrinkles are "
                                 "shorter than the wall can resolve and the half-space limit (surface_limit) answers")
            object.__setattr__(self, name, modes)
        if not self.modes:
            raise InputError("modes: at least one mode m >= 1 is needed")
        if set(self.modes) & set(self.beyond):
            raise InputError(f"modes {sorted(set(self.modes) & set(self.beyond))} are both in modes and beyond")
        choice("electrical reading", self.electrical, ELECTRICAL_READINGS)
        xtol = number("xtol", self.xtol)
        if not 0.0 < xtol < 0.1:
            raise InputError(f"xtol = {xtol} must lie in (0, 0.1): it is a tolerance in λ_i")
        object.__setattr__(self, "xtol", xtol)
        object.__setattr__(self, "scan_points", integer("scan_points", self.scan_points, 3))
        positive(self, ("steps_per_decay",))
        check_domain("stability", self)

    @property
    def all_modes(self) -> tuple[int, ...]:
        return tuple(self.modes) + tuple(self.beyond)


@dataclass(frozen=True)
class Stepping:
    """The pseudo-arclength steps of a finite-element path, in the mean-displacement metric plus the stepped load
    (the scene keys `ds`, `ds_min`, `ds_max`, `max_steps` of [fem] and [postbuckling]): the first step ds, the
    bounds ds_min <= ds <= ds_max of the step control, at most max_steps points.  `reproduction.fem.steps` turns
    them into the continuation's settings."""

    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_steps: int = 400

    def check_steps(self, section: str) -> None:
        """Positive steps with ds_min <= ds <= ds_max and max_steps >= 1 (`section` names the scene table)."""
        steps(self, section)
        object.__setattr__(self, "max_steps", integer("max_steps", self.max_steps, 1))


@dataclass(frozen=True)
class FemSettings(Stepping):
    """Finite elements (Section 5): the model (the paper's axisymmetric section, or the whole shell in 3D), the
    mesh density, the bulk modulus ratio K/mu, the linear solver (direct: MUMPS; iterative: for large 3D
    meshes), and the detection along the fundamental branch (the `fem` ask): its `Stepping`, how many bifurcations to
    find before stopping, how many eigenvalues of the tangent to compute at each point."""

    model: str = "axisymmetric"
    mesh: str = "coarse"
    K: float = 1e3
    solver: str = "direct"
    max_bifurcations: int = 1
    nev: int = 6
    # the 3D model: its (2m+1)-fold clusters need more eigenpairs (two clusters of m = 5..6: 24)
    nev_3d: int = 30
    # write the fields of the FE asks into <out>/fields/ (XDMF for ParaView, docs/fem.md); None: yes
    fields: bool | None = None

    def __post_init__(self) -> None:
        if self.fields is not None and not isinstance(self.fields, bool):
            raise InputError(f"fem.fields = {quote(self.fields)}: expected true or false")
        choice("finite-element model", self.model, FEM_MODELS)
        choice("mesh", self.mesh, MESHES)
        choice("linear solver", self.solver, LINEAR_SOLVERS)
        positive(self, ("K",))
        self.check_steps("fem")
        for name, least in (("max_bifurcations", 1), ("nev", 1), ("nev_3d", 1)):
            object.__setattr__(self, name, integer(name, getattr(self, name), least))
        check_domain("fem", self)


@dataclass(frozen=True)
class PostbucklingSettings(Stepping):
    """Post-buckling branches (Section 5.3), followed by pseudo-arclength in P̄ on each side of the loading.

    method "imperfect" (the paper's): the mesh moved by delta_A R_o times the critical mode (`shape`: the FE
    eigenvector at the impedance threshold, the impedance method's mode shape, or P_m(cos Θ) e_R), for the
    signs `signs`; method "switch": the perfect mesh to the eigenvalue crossing, then along +-the null vector.
    The critical mode is the scene's stability threshold on that side (`stability.modes`).  A branch stops
    when ``|A| > A_max``, P̄ leaves [P_min, P_max], after max_steps, before the inner surface reaches the centre
    (λ_i < lambda_i_min) or the poles touch (gap < pole_gap_min R_o; the model has no contact).
    ds, ds_min, ds_max, max_steps: the `Stepping` of the branches, in P̄ (their ds_max is 0.04).  workers: how
    many processes compute independent branches side by side (at most the cores; 1: one after the other); not a
    part of any result.  controls: beyond the paper, the unstable directions under these controls ("Q" charge for
    voltage, "gas" with a reservoir v̄_res = `reservoir`, or "volume" for pressure) are counted too at every point
    of a branch (the same states; `fem/axisymmetric/controls.py`), in columns n_unstable_Q, n_unstable_gas,
    n_unstable_volume."""

    method: str = "imperfect"
    delta_A: float = 1e-5
    signs: str = "both"
    shape: str = "eigenvector"
    A_max: float = 0.3
    P_min: float = -1.2
    P_max: float = 0.2
    ds_max: float = 0.04  # the branches' own bound (`Stepping`: the other steps)
    lambda_i_min: float = 0.01
    pole_gap_min: float = 0.02
    workers: int = 2
    controls: tuple[str, ...] = ()
    reservoir: float = 0.0

    def __post_init__(self) -> None:
        choice("post-buckling method", self.method, POSTBUCKLING_METHODS)
        controls = (self.controls,) if isinstance(self.controls, str) else tuple(self.controls)
        for control in controls:
            choice("control counted along the branches", control, COUNTED_CONTROLS)
        if "gas" in controls and "volume" in controls:
            raise InputError("gas and volume control both hold the cavity: count one of them per scene")
        object.__setattr__(self, "controls", tuple(dict.fromkeys(controls)))
        reservoir = number("reservoir volume v̄_res", self.reservoir)
        if reservoir < 0.0 or (reservoir != 0.0 and "gas" not in controls):
            raise InputError(f"reservoir v̄_res = {reservoir}: a reservoir (>= 0) goes with the gas control count")
        object.__setattr__(self, "reservoir", reservoir)
        choice("imperfection signs", self.signs, SIGNS)
        choice("imperfection shape", self.shape, IMPERFECTION_SHAPES)
        delta = number("delta_A", self.delta_A)
        if not 0.0 < delta < 0.01:
            raise InputError(f"delta_A = {delta}: an imperfection needs 0 < delta_A < 0.01 (R_o = 1); its sign is "
                             "set by `signs`")
        object.__setattr__(self, "delta_A", delta)
        positive(self, ("A_max", "lambda_i_min", "pole_gap_min"))
        self.check_steps("postbuckling")
        for name in ("P_min", "P_max"):
            object.__setattr__(self, name, number(name, getattr(self, name)))
        if not self.P_min <= 0.0 <= self.P_max or self.P_min == self.P_max:
            raise InputError(f"P̄ range [{self.P_min}, {self.P_max}] must contain the load-free start P̄ = 0")
        object.__setattr__(self, "workers", integer("workers", self.workers, 1))
        check_domain("postbuckling", self)

    @property
    def deltas(self) -> tuple[float, ...]:
        """The signed imperfection amplitudes of the "imperfect" method, in the order they are run."""
        return {"both": (self.delta_A, -self.delta_A), "+": (self.delta_A,), "-": (-self.delta_A,)}[self.signs]


@dataclass(frozen=True)
class WhichBranchSettings:
    """Which branch a balloon takes at the first (2m+1)-fold threshold of the 3D model (the `which_branch` ask,
    `reproduction.studies.which_branch`): the mesh moved radially by an imperfection of RMS `imperfection` (R_o = 1)
    along each isotropy type of the critical degree (`types`; empty: all of them) and at random (one per seed in
    `seeds`), each path followed through its limit point until A passes `A_end`; `axisymmetric`: also the
    axisymmetric model's path with the same imperfection."""

    seeds: tuple[int, ...] = (1, 2, 3)
    types: tuple[str, ...] = ()
    imperfection: float = 1e-4
    A_end: float = 0.08
    axisymmetric: bool = True

    def __post_init__(self) -> None:
        seeds = (self.seeds,) if isinstance(self.seeds, (int, float)) else tuple(self.seeds)
        object.__setattr__(self, "seeds", tuple(dict.fromkeys(integer("seed", k, 0) for k in seeds)))
        types = (self.types,) if isinstance(self.types, str) else tuple(self.types)
        object.__setattr__(self, "types", tuple(dict.fromkeys(str(t) for t in types)))
        delta = number("imperfection", self.imperfection)
        if not 0.0 < delta < 0.01:
            raise InputError(f"imperfection {delta:g}: the RMS radial displacement of the nodes needs "
                             "0 < delta < 0.01 (R_o = 1)")
        object.__setattr__(self, "imperfection", delta)
        A_end = number("A_end", self.A_end)
        if not 0.0 < A_end < 1.0:
            raise InputError(f"A_end = {A_end:g}: the amplitude at which the paths stop must lie in (0, 1)")
        object.__setattr__(self, "A_end", A_end)
        if not isinstance(self.axisymmetric, bool):
            raise InputError(f"axisymmetric must be true or false, got {quote(self.axisymmetric)}")
        check_domain("which_branch", self)


@dataclass(frozen=True)
class Numerics:
    """The radially symmetric solution: Gauss-Legendre points per layer, and the points of the loading curve."""

    quadrature_points: int = 48
    curve_points: int = 400

    def __post_init__(self) -> None:
        object.__setattr__(self, "quadrature_points", integer("quadrature_points", self.quadrature_points, 2))
        object.__setattr__(self, "curve_points", integer("curve_points", self.curve_points, 2))
        check_domain("numerics", self)


#: The parameters a boundary is traced in or designed by (reproduction.boundaries.trace.PARAMETERS), with the
#: spelling the command line also accepts.
TRACED_PARAMETERS = ("te", "td", "mu_ratio", "V", "P")
SPELLINGS = {"mu-ratio": "mu_ratio"}
#: What the trace ask traces: the marginal curves of the modes with their envelope and mode switches, the limit
#: points of the loading curve (the folds), the turn of one mode (a codimension-two point) along a second parameter.
TRACE_CURVES = ("marginal", "folds", "turn")
#: The instabilities a design suppresses and the parameters it may vary.
DESIGN_KINDS = ("necking", "wrinkling", "buckling")
DESIGN_VARIED = ("te", "td", "mu_ratio")


def parameter_name(field: str, text: str, options: tuple[str, ...] = TRACED_PARAMETERS) -> str:
    """A parameter's name (`mu-ratio` spelt as on the command line is `mu_ratio`), one of `options`."""
    name = SPELLINGS.get(text, text)
    if name not in options:
        raise InputError(f"{field}: unknown parameter {quote(text)}: expected one of {', '.join(options)}")
    return name


def span(field: str, text: Any) -> tuple[str, float, float]:
    """`NAME=A:B`: a parameter and the two ends of its range, A != B (A > B traces downwards)."""
    if not isinstance(text, str) or "=" not in text or ":" not in text:
        raise InputError(f"{field} = {quote(text)}: expected NAME=A:B, e.g. te=0.3:0.95")
    name, _, ends = text.partition("=")
    name = parameter_name(field, name.strip())
    try:
        a, b = (float(x) for x in ends.split(":"))
    except ValueError:
        raise InputError(f"{field} = {quote(text)}: expected NAME=A:B with A and B two numbers") from None
    a, b = number(f"{field} start", a), number(f"{field} end", b)
    if a == b:
        raise InputError(f"{field} = {quote(text)}: the range must have two different ends")
    return name, a, b


def span_text(name: str, a: float, b: float) -> str:
    return f"{name}={a!r}:{b!r}"


@dataclass(frozen=True)
class TraceSettings:
    """The `trace` ask (Section 4.2, Figs. 4, 6, 7; `reproduction.boundaries.trace`): boundaries continued in a scene
    parameter, not scanned.  `over`: the parameter and its range, "te=0.3:0.95" (te, td, mu_ratio, or the held load:
    V under pressure control, P under voltage control).  `side`: the side of the loading path (None: its first
    side).  `curves`: "marginal" (every mode of `stability.modes` traced, `stability.beyond` searched at the
    `checks` fresh looks and, if `follow_beyond`, traced too where one comes first: the envelope and its mode
    switches), "folds" (the limit points of the loading curve), "turn" (where two roots of mode `mode` meet,
    located within the range of `over` and traced along the second parameter `along`, "mu_ratio=0.1:10").  `at`:
    values visited exactly, of `over` (marginal, folds) or of `along` (turn)."""

    over: str | None = None
    side: str | None = None
    curves: tuple[str, ...] = ("marginal", "folds")
    at: tuple[float, ...] = ()
    checks: int = 3
    follow_beyond: bool = True
    along: str | None = None
    mode: int = 1

    def __post_init__(self) -> None:
        for name in ("over", "along"):
            if getattr(self, name) is not None:
                parameter, a, b = span(f"[trace] {name}", getattr(self, name))
                check_parameter(f"[trace] {name}", parameter, a, b)
                object.__setattr__(self, name, span_text(parameter, a, b))
        if self.side is not None:
            choice("[trace] side", self.side, ("compression", "extension"))
        curves = (self.curves,) if isinstance(self.curves, str) else tuple(self.curves)
        for curve in curves:
            choice("[trace] curve", curve, TRACE_CURVES)
        if not curves:
            raise InputError(f"[trace] curves: at least one of {', '.join(TRACE_CURVES)}")
        object.__setattr__(self, "curves", tuple(dict.fromkeys(curves)))
        at = (self.at,) if isinstance(self.at, (int, float)) else tuple(self.at)
        object.__setattr__(self, "at", tuple(number("[trace] at", v) for v in at))
        visited = self.along if "turn" in self.curves else self.over  # `at` holds values of this span's parameter
        if visited is not None:
            check_parameter("[trace] at", span("[trace] at", visited)[0], *self.at)
        object.__setattr__(self, "checks", integer("[trace] checks", self.checks, 2))
        object.__setattr__(self, "mode", integer("[trace] mode", self.mode, 1))
        if not isinstance(self.follow_beyond, bool):
            raise InputError(f"[trace] follow_beyond must be true or false, got {quote(self.follow_beyond)}")
        if "turn" in self.curves:
            if self.along is None:
                raise InputError("[trace] the turn curve is traced along a second parameter: give along = NAME=A:B")
            if self.along_span[0] == (self.span[0] if self.over else None):
                raise InputError(f"[trace] along = {self.along}: the second parameter must differ from over's")
            if self.at and len(self.curves) > 1:
                raise InputError("[trace] at: values of `along` for the turn, of `over` for the others: ask the turn "
                                 "in a scene of its own")
        elif self.along is not None:
            raise InputError("[trace] along is the second parameter of the turn curve: add \"turn\" to curves")
        check_domain("trace", self)

    @property
    def span(self) -> tuple[str, float, float]:
        """(parameter, start, end) of `over`."""
        if self.over is None:
            raise InputError("the trace ask needs [trace] over = NAME=A:B (e.g. te=0.3:0.95)")
        return span("[trace] over", self.over)

    @property
    def along_span(self) -> tuple[str, float, float]:
        return span("[trace] along", self.along)


@dataclass(frozen=True)
class DesignSettings:
    """The `design` ask (Section 4.2.3, Fig. 7; `reproduction.boundaries.design`): the boundary value of `vary` (te,
    td, mu_ratio; the search starts from the scene's value) at which `suppress` (necking, wrinkling, buckling) is
    just suppressed on the scene's path, before the scene's value of the stepped load (P̄ under pressure control,
    V̄ under voltage control) or along the whole path if it is 0; `range`: the values of `vary` searched (None:
    its whole range)."""

    suppress: str | None = None
    vary: str | None = None
    range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.suppress is not None:
            choice("[design] instability to suppress", self.suppress, DESIGN_KINDS)
        if self.vary is not None:
            object.__setattr__(self, "vary", parameter_name("[design] vary", self.vary, DESIGN_VARIED))
        object.__setattr__(self, "range", pair("[design] range", self.range))
        if self.range is not None and self.vary is not None:
            check_parameter("[design] range", self.vary, *self.range)
