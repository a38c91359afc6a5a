"""Scenes: the one description of a case.

A scene holds the geometry (t^d, t^e), the materials (mu^e/mu^d, G^d, G^e), the loading path (which load is
stepped, the fixed one, the direction), what is asked and every numerical setting, post-buckling included.  It
is immutable, validates itself on construction (raising `InputError` with the parameter and the reason),
serialises to and from JSON and TOML, and decides which physics is present.  `reproduction.pipeline` computes
exactly the scene's `asks` and only the physics present: no electric problem without a voltage or a DE layer,
no elastic layer at t^e = 1, no finite elements unless "fem", "postbuckling" or "which_branch" is asked.

Every default of the project is defined here, once: the command line, the figures and the claims read them.

Geometry (Section 2.2): R_o = 1, t^e = R_m/R_o, t^d = R_i/R_m, so R_m = t^e and R_i = t^d t^e.
t^e = 1 is the DE monolayer (no elastic layer), t^d = 1 the elastic monolayer (no DE layer).
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from dataclasses import dataclass, field
from typing import Any, Mapping

from reproduction.errors import InputError

#: G^d = G^e of the paper (Section 4.1, unfilled vulcanised rubber).
PAPER_GENT = 97.2
#: The paper searches m = 1..11; the project's default goes to 60 (the thin-shell end needs more).
PAPER_MODES = tuple(range(1, 12))
DEFAULT_MODES = tuple(range(1, 61))
#: Largest mode the impedance solver is asked for: beyond it the half-space limit (`surface_limit`) answers.
MAX_MODE = 2000

MATERIAL_MODELS = ("gent", "neo-hookean")
CONTROLS = ("P", "V", "Q", "gas", "volume")
#: The loads that hold the cavity (pressure, a fixed amount of gas, a prescribed volume) and the electrodes
#: (voltage, charge): a loading path steps one of them and holds one of the other kind (reproduction.physics.controls).
MECHANICAL_CONTROLS = ("P", "gas", "volume")
#: The controls whose stability the finite-element branches can count besides pressure and voltage control.
COUNTED_CONTROLS = ("Q", "gas", "volume")
ELECTRICAL_CONTROLS = ("V", "Q")
#: The controls whose paths only inflate (a voltage, a charge or a gas cannot deflate the balloon).
INFLATING_CONTROLS = ("V", "Q", "gas")
ASKS = ("fundamental", "limit_points", "stability", "fem", "postbuckling", "which_branch")
SIDES = ("compression", "extension", "both")
# How the coating meets the electrode at r_m in the incremental problem (see docs/incremental.md).
ELECTRICAL_READINGS = ("grounded-interface", "passive-coating")
MESHES = ("coarse", "default", "paper")
FEM_MODELS = ("axisymmetric", "3d")
LINEAR_SOLVERS = ("direct", "iterative")
IMPERFECTION_SHAPES = ("eigenvector", "impedance", "legendre")
POSTBUCKLING_METHODS = ("imperfect", "switch")
SIGNS = ("both", "+", "-")


def _number(name: str, value: Any, allow_inf: bool = False) -> float:
    """value as a float, refusing NaN always and +-inf unless it means something (`allow_inf`)."""
    if isinstance(value, bool):
        raise InputError(f"{name} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(x):
        raise InputError(f"{name} must be a number, got NaN")
    if math.isinf(x) and not allow_inf:
        raise InputError(f"{name} must be finite, got {x}")
    return x


def _integer(name: str, value: Any, least: int) -> int:
    if isinstance(value, bool) or not float(_number(name, value)).is_integer():
        raise InputError(f"{name} must be an integer, got {value!r}")
    n = int(value)
    if n < least:
        raise InputError(f"{name} = {n} must be >= {least}")
    return n


def parse_modes(text: str) -> tuple[int, ...]:
    """`1-11` (a range), `2,5` (a list) or `5` (one mode), as in scene files and on the command line."""
    try:
        if "-" in text:
            lo, hi = (int(x) for x in text.split("-"))
            modes = (lo, hi)
        else:
            modes = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise InputError(f"modes {text!r}: expected a range 1-11, a list 2,5 or one mode 5") from None
    if not modes or min(modes) < 1:
        raise InputError(f"modes {text!r}: modes are integers >= 1 (m = 0 is the radially symmetric increment)")
    if max(modes) > MAX_MODE:
        raise InputError(f"modes {text!r}: m = {max(modes)} is above {MAX_MODE}; beyond it the wrinkles are shorter "
                         "than the wall can resolve and the half-space limit (surface_limit) answers")
    return tuple(range(modes[0], modes[1] + 1)) if "-" in text else modes


def modes_text(modes: tuple[int, ...]) -> str | list[int]:
    """The compact form of `parse_modes` for a contiguous range, else the list."""
    if len(modes) > 2 and list(modes) == list(range(modes[0], modes[-1] + 1)):
        return f"{modes[0]}-{modes[-1]}"
    return list(modes)


def _choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    if value not in options:
        raise InputError(f"unknown {name} {value!r}: expected one of {', '.join(options)}")
    return value


def _positive(obj, names: tuple[str, ...], allow_inf: bool = False) -> None:
    for name in names:
        x = _number(name, getattr(obj, name), allow_inf)
        if not x > 0.0:
            raise InputError(f"{name} = {x} must be positive")
        object.__setattr__(obj, name, x)


def _steps(obj, section: str) -> None:
    """Continuation steps ds_min <= ds <= ds_max, all positive."""
    _positive(obj, ("ds", "ds_min", "ds_max"))
    if not obj.ds_min <= obj.ds <= obj.ds_max:
        raise InputError(f"[{section}] steps must satisfy ds_min <= ds <= ds_max, got {obj.ds_min}, {obj.ds}, "
                         f"{obj.ds_max}")


def _pair(name: str, value: Any) -> tuple[float, float] | None:
    if value is None:
        return None
    try:
        lo, hi = (_number(name, x) for x in value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a pair (min, max), got {value!r}") from None
    if not lo < hi:
        raise InputError(f"{name} = ({lo}, {hi}) must satisfy min < max")
    return lo, hi


@dataclass(frozen=True)
class Geometry:
    """Radius ratios t^d = R_i/R_m of the DE layer and t^e = R_m/R_o of the elastic layer, R_o = 1."""

    td: float
    te: float

    def __post_init__(self) -> None:
        for name in ("td", "te"):
            t = _number(f"radius ratio t^{name[1]}", getattr(self, name))
            if not 0.0 < t <= 1.0:
                raise InputError(f"radius ratio t^{name[1]} = {t} is outside (0, 1]: it is an inner over an outer radius")
            object.__setattr__(self, name, t)
        if self.td == 1.0 and self.te == 1.0:
            raise InputError("t^d = t^e = 1 leaves no wall: at least one layer must have t < 1")

    R_o = 1.0

    @property
    def R_m(self) -> float:
        return self.te

    @property
    def R_i(self) -> float:
        return self.td * self.te

    @property
    def has_de_layer(self) -> bool:
        return self.td < 1.0

    @property
    def has_elastic_layer(self) -> bool:
        return self.te < 1.0


#: Beyond this modulus ratio the coating is rigid to the precision of the solvers (its stresses overflow the
#: DE layer's by 10 orders): a bound of the numerics, not of the physics.
MU_RATIO_RANGE = (1e-6, 1e6)


@dataclass(frozen=True)
class Material:
    """Gent solids (eq. energy): shear modulus ratio mu^e/mu^d (mu^d = 1) and stiffening parameters G^d, G^e.

    `model="neo-hookean"` is the limit G -> infinity of both layers; `Gd` or `Ge` may also be `math.inf`
    individually.
    """

    mu_ratio: float = 1.0
    Gd: float = PAPER_GENT
    Ge: float = PAPER_GENT
    model: str = "gent"

    def __post_init__(self) -> None:
        _choice("material model", self.model, MATERIAL_MODELS)
        mu = _number("modulus ratio mu^e/mu^d", self.mu_ratio)
        if not mu > 0.0:
            raise InputError(f"modulus ratio mu^e/mu^d = {mu} must be positive")
        lo, hi = MU_RATIO_RANGE
        if not lo <= mu <= hi:
            raise InputError(f"modulus ratio mu^e/mu^d = {mu:g} is outside [{lo:g}, {hi:g}]: beyond it one layer is "
                             "rigid or void to the solvers' precision")
        object.__setattr__(self, "mu_ratio", mu)
        for name in ("Gd", "Ge"):
            G = math.inf if self.model == "neo-hookean" else _number(f"Gent parameter {name}", getattr(self, name),
                                                                      allow_inf=True)
            if not G > 0.0:
                raise InputError(f"Gent parameter {name} = {G} must be positive (it bounds I_1 - 3)")
            object.__setattr__(self, name, G)

    @classmethod
    def neo_hookean(cls, mu_ratio: float = 1.0) -> "Material":
        return cls(mu_ratio=mu_ratio, model="neo-hookean")


@dataclass(frozen=True)
class Loading:
    """The loading path: the control parameter is stepped, the other load is held fixed.

    control = "P": pressure-controlled at fixed V̄ (the value `V`); control = "V": voltage-controlled at fixed P̄
    (the value `P`).  `side`: the direction of the path from its load-free start, "compression" (λ_i
    decreasing, P̄ < 0), "extension" (λ_i increasing) or "both"; a voltage-controlled path only inflates.
    `lambda_range` bounds the inner stretch of every path and curve (None: the whole range the material allows).
    `lambda_i`: the equilibrium the "fundamental" ask reports is the one at this inner stretch (its load
    follows) instead of those at the loads P̄, V̄.

    Beyond the paper (reproduction.physics.controls, docs/incremental.md §10), a path steps one load and holds
    one of the other kind: the cavity is held by the pressure P̄, by a fixed amount of ideal gas `gas_amount`
    n̄ = P̄ (v̄_cav + v̄_res) with an optional reservoir of volume `reservoir` v̄_res, or by its volume `volume`
    v̄_cav = (r_i/R_o)^3 (volumes in units of 4π R_o^3/3, n̄ in units of μ^d 4π R_o^3/3); the electrodes by
    the voltage V̄ or by the charge `Q` Q̄ = Q/(4π R_o^2 √(ε μ^d)) = r^2 D_r (so that V = Q̄ (1/r_i - 1/r_m)).
    control "Q" steps the charge at fixed P̄ (or at the fixed `gas_amount`), "gas" the amount of gas and
    "volume" the cavity volume at fixed V̄ (or at the fixed charge `Q`); with `Q` given, control "P" steps the
    pressure at fixed charge.  `breakdown`: the breakdown field Ē_B0 (Ē = E √(ε/μ^d)), Ē_B = Ē_B0 λ_i^k with
    k = `breakdown_exponent` (reproduction.physics.breakdown); every path ends where the field at the inner electrode
    reaches it.
    """

    control: str = "P"
    V: float = 0.0
    P: float = 0.0
    side: str = "both"
    lambda_range: tuple[float, float] | None = None
    lambda_i: float | None = None
    Q: float | None = None
    gas_amount: float | None = None
    reservoir: float = 0.0
    volume: float | None = None
    breakdown: float | None = None
    breakdown_exponent: float = 0.0

    def __post_init__(self) -> None:
        _choice("control parameter", self.control, CONTROLS)
        _choice("side", self.side, SIDES)
        V = _number("voltage V̄", self.V)
        if V < 0.0:
            raise InputError(f"voltage V̄ = {V} must be >= 0 (the response is even in V̄)")
        object.__setattr__(self, "V", V)
        object.__setattr__(self, "P", _number("pressure P̄", self.P))
        window = _pair("lambda_range", self.lambda_range)
        if window is not None and not window[0] > 0.0:
            raise InputError(f"lambda_range = {window} must have min > 0 (a stretch)")
        object.__setattr__(self, "lambda_range", window)
        if self.lambda_i is not None:
            lam = _number("inner stretch lambda_i", self.lambda_i)
            if not lam > 0.0:
                raise InputError(f"inner stretch lambda_i = {lam} must be positive")
            object.__setattr__(self, "lambda_i", lam)
        self._check_controls()

    def _check_controls(self) -> None:
        """The loads beyond pressure and voltage: finite, of the right sign, and not two loads that would hold the same thing."""
        for name, label, least in (("Q", "charge Q̄", 0.0), ("gas_amount", "gas amount n̄", None),
                                   ("volume", "cavity volume v̄_cav", None), ("breakdown", "breakdown field Ē_B0", None)):
            value = getattr(self, name)
            if value is None:
                continue
            x = _number(label, value)
            if least is None and not x > 0.0:
                raise InputError(f"{label} = {x} must be positive")
            if least is not None and x < least:
                raise InputError(f"{label} = {x} must be >= 0 (the response is even in Q̄)")
            object.__setattr__(self, name, x)
        reservoir = _number("reservoir volume v̄_res", self.reservoir)
        if reservoir < 0.0:
            raise InputError(f"reservoir volume v̄_res = {reservoir} must be >= 0")
        object.__setattr__(self, "reservoir", reservoir)
        object.__setattr__(self, "breakdown_exponent", _number("breakdown exponent k", self.breakdown_exponent))
        if self.control == "V" and self.Q is not None:
            raise InputError("control V steps the voltage and the charge follows: drop Q̄ (control Q steps the charge)")
        if self.electrical == "Q" and self.V != 0.0:
            raise InputError(f"give the voltage V̄ = {self.V} or the charge Q̄, not both: one follows from the other")
        if self.gas_amount is not None and self.control in ("P", "volume"):
            raise InputError(f"control {self.control} holds the cavity by its {'pressure' if self.control == 'P' else 'volume'}: "
                             "a gas amount does not apply")
        if self.mechanical == "gas" and self.P != 0.0:
            raise InputError(f"under gas control the pressure follows from the gas amount: drop P̄ = {self.P}")
        if self.reservoir != 0.0 and self.mechanical != "gas":
            raise InputError("a reservoir only applies to gas control (control gas, or control V/Q with a gas amount)")
        if self.volume is not None and self.control != "volume":
            raise InputError("a prescribed cavity volume needs control volume")

    @property
    def mechanical(self) -> str:
        """What holds the cavity: "P" (the pressure), "gas" (a fixed amount of gas) or "volume"."""
        if self.control in MECHANICAL_CONTROLS:
            return self.control
        return "gas" if self.gas_amount is not None else "P"

    @property
    def electrical(self) -> str:
        """What holds the electrodes: "V" (the voltage) or "Q" (the charge)."""
        return "Q" if self.control == "Q" or self.Q is not None else "V"

    @property
    def charge(self) -> float:
        """Q̄ of the loads (0 when not given)."""
        return 0.0 if self.Q is None else self.Q

    @property
    def fixed(self) -> float:
        """The load held fixed along the path: V̄ (or Q̄) under a mechanical control, P̄ (or n̄) under an
        electrical one."""
        if self.control in MECHANICAL_CONTROLS:
            return self.charge if self.electrical == "Q" else self.V
        return self.gas_amount if self.mechanical == "gas" else self.P

    @property
    def held(self) -> str:
        """What holds the other kind of load along the path: the electrical one ("V", "Q") under a mechanical
        control, the mechanical one ("P", "gas", "volume") under an electrical one; its value is `fixed`."""
        return self.electrical if self.control in MECHANICAL_CONTROLS else self.mechanical

    @property
    def bordering(self) -> tuple[str, ...]:
        """The loads of the path beyond pressure and voltage, stepped or held (charge, gas, volume): each borders
        the finite-element tangent with one row and column (docs/incremental.md §10)."""
        return tuple(k for k in (self.control, self.held) if k not in ("P", "V"))

    @property
    def sides(self) -> tuple[str, ...]:
        """The directions followed: a voltage-, charge- or gas-controlled path only inflates."""
        if self.control in INFLATING_CONTROLS:
            return ("extension",)
        return ("compression", "extension") if self.side == "both" else (self.side,)


@dataclass(frozen=True)
class StabilitySettings:
    """Linear stability (Section 3) along each side of the loading path.

    `modes`: each is followed along the whole path (its first root is reported); `beyond`: further modes searched
    only before the threshold found with `modes` (they are reported if one comes first; the paper searches
    1..11 and the project checks up to 60 this way).  `xtol`: absolute tolerance of the roots in λ_i;
    `scan_points`: least number of grid points that bracket them; `steps_per_decay`: RK4 steps per unit of
    M |Δ ln r| of the impedance integration (docs/accuracy.md).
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
                modes = tuple(_integer("mode m", m, 1) for m in given)
            except InputError as err:
                raise InputError(f"{name}: {err} (m = 0 is the radially symmetric increment)") from None
            if modes and max(modes) > MAX_MODE:
                raise InputError(f"{name}: mode m = {max(modes)} is above {MAX_MODE}; beyond it the wrinkles are "
                                 "shorter than the wall can resolve and the half-space limit (surface_limit) answers")
            object.__setattr__(self, name, modes)
        if not self.modes:
            raise InputError("modes: at least one mode m >= 1 is needed")
        if set(self.modes) & set(self.beyond):
            raise InputError(f"modes {sorted(set(self.modes) & set(self.beyond))} are both in modes and beyond")
        _choice("electrical reading", self.electrical, ELECTRICAL_READINGS)
        xtol = _number("xtol", self.xtol)
        if not 0.0 < xtol < 0.1:
            raise InputError(f"xtol = {xtol} must lie in (0, 0.1): it is a tolerance in λ_i")
        object.__setattr__(self, "xtol", xtol)
        object.__setattr__(self, "scan_points", _integer("scan_points", self.scan_points, 3))
        _positive(self, ("steps_per_decay",))

    @property
    def all_modes(self) -> tuple[int, ...]:
        return tuple(self.modes) + tuple(self.beyond)


@dataclass(frozen=True)
class FemSettings:
    """Finite elements (Section 5): the model (the paper's axisymmetric section, or the whole shell in 3D), the
    mesh density, the bulk modulus ratio K/mu, the linear solver (direct: MUMPS; iterative: for large 3D
    meshes), and the detection along the fundamental branch (the `fem` ask): pseudo-arclength steps (in the
    mean-displacement metric plus the stepped load, as for the post-buckling branches), how many bifurcations to
    find before stopping, how many eigenvalues of the tangent to compute at each point."""

    model: str = "axisymmetric"
    mesh: str = "coarse"
    K: float = 1e3
    solver: str = "direct"
    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_steps: int = 400
    max_bifurcations: int = 1
    nev: int = 6
    # the 3D model: its (2m+1)-fold clusters need more eigenpairs (two clusters of m = 5..6: 24)
    nev_3d: int = 30

    def __post_init__(self) -> None:
        _choice("finite-element model", self.model, FEM_MODELS)
        _choice("mesh", self.mesh, MESHES)
        _choice("linear solver", self.solver, LINEAR_SOLVERS)
        _positive(self, ("K",))
        _steps(self, "fem")
        for name, least in (("max_steps", 1), ("max_bifurcations", 1), ("nev", 1), ("nev_3d", 1)):
            object.__setattr__(self, name, _integer(name, getattr(self, name), least))


@dataclass(frozen=True)
class PostbucklingSettings:
    """Post-buckling branches (Section 5.3), followed by pseudo-arclength in P̄ on each side of the loading.

    method "imperfect" (the paper's): the mesh moved by delta_A R_o times the critical mode (`shape`: the FE
    eigenvector at the impedance threshold, the impedance method's mode shape, or P_m(cos Θ) e_R), for the
    signs `signs`; method "switch": the perfect mesh to the eigenvalue crossing, then along +-the null vector.
    The critical mode is the scene's stability threshold on that side (`stability.modes`).  A branch stops
    when |A| > A_max, P̄ leaves [P_min, P_max], after max_steps, before the inner surface reaches the centre
    (λ_i < lambda_i_min) or the poles touch (gap < pole_gap_min R_o; the model has no contact).
    ds, ds_min, ds_max: arclength steps in the mean-displacement metric plus P̄.  workers: how many processes
    compute independent branches side by side (at most the cores; 1: one after the other); not a part of any
    result.  controls: beyond the paper, the unstable directions under these controls ("Q" charge for voltage,
    "gas" with a reservoir v̄_res = `reservoir`, or "volume" for pressure) are counted too at every point of a
    branch (the same states; `fem/axisymmetric/controls.py`), in columns n_unstable_Q, n_unstable_gas, n_unstable_volume."""

    method: str = "imperfect"
    delta_A: float = 1e-5
    signs: str = "both"
    shape: str = "eigenvector"
    A_max: float = 0.3
    P_min: float = -1.2
    P_max: float = 0.2
    ds: float = 0.01
    ds_min: float = 1e-6
    ds_max: float = 0.04
    max_steps: int = 400
    lambda_i_min: float = 0.01
    pole_gap_min: float = 0.02
    workers: int = 2
    controls: tuple[str, ...] = ()
    reservoir: float = 0.0

    def __post_init__(self) -> None:
        _choice("post-buckling method", self.method, POSTBUCKLING_METHODS)
        controls = (self.controls,) if isinstance(self.controls, str) else tuple(self.controls)
        for control in controls:
            _choice("control counted along the branches", control, COUNTED_CONTROLS)
        if "gas" in controls and "volume" in controls:
            raise InputError("gas and volume control both hold the cavity: count one of them per scene")
        object.__setattr__(self, "controls", tuple(dict.fromkeys(controls)))
        reservoir = _number("reservoir volume v̄_res", self.reservoir)
        if reservoir < 0.0 or (reservoir != 0.0 and "gas" not in controls):
            raise InputError(f"reservoir v̄_res = {reservoir}: a reservoir (>= 0) goes with the gas control count")
        object.__setattr__(self, "reservoir", reservoir)
        _choice("imperfection signs", self.signs, SIGNS)
        _choice("imperfection shape", self.shape, IMPERFECTION_SHAPES)
        delta = _number("delta_A", self.delta_A)
        if not 0.0 < delta < 0.01:
            raise InputError(f"delta_A = {delta}: an imperfection needs 0 < delta_A < 0.01 (R_o = 1); its sign is "
                             "set by `signs`")
        object.__setattr__(self, "delta_A", delta)
        _positive(self, ("A_max", "lambda_i_min", "pole_gap_min"))
        _steps(self, "postbuckling")
        for name in ("P_min", "P_max"):
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        if not self.P_min <= 0.0 <= self.P_max or self.P_min == self.P_max:
            raise InputError(f"P̄ range [{self.P_min}, {self.P_max}] must contain the load-free start P̄ = 0")
        object.__setattr__(self, "max_steps", _integer("max_steps", self.max_steps, 1))
        object.__setattr__(self, "workers", _integer("workers", self.workers, 1))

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
        object.__setattr__(self, "seeds", tuple(dict.fromkeys(_integer("seed", k, 0) for k in seeds)))
        types = (self.types,) if isinstance(self.types, str) else tuple(self.types)
        object.__setattr__(self, "types", tuple(dict.fromkeys(str(t) for t in types)))
        delta = _number("imperfection", self.imperfection)
        if not 0.0 < delta < 0.01:
            raise InputError(f"imperfection {delta:g}: the RMS radial displacement of the nodes needs "
                             "0 < delta < 0.01 (R_o = 1)")
        object.__setattr__(self, "imperfection", delta)
        A_end = _number("A_end", self.A_end)
        if not 0.0 < A_end < 1.0:
            raise InputError(f"A_end = {A_end:g}: the amplitude at which the paths stop must lie in (0, 1)")
        object.__setattr__(self, "A_end", A_end)
        if not isinstance(self.axisymmetric, bool):
            raise InputError(f"axisymmetric must be true or false, got {self.axisymmetric!r}")


@dataclass(frozen=True)
class Numerics:
    """The radially symmetric solution: Gauss-Legendre points per layer, and the points of the loading curve."""

    quadrature_points: int = 48
    curve_points: int = 400

    def __post_init__(self) -> None:
        object.__setattr__(self, "quadrature_points", _integer("quadrature_points", self.quadrature_points, 2))
        object.__setattr__(self, "curve_points", _integer("curve_points", self.curve_points, 2))


PARTS = {"geometry": Geometry, "material": Material, "loading": Loading, "stability": StabilitySettings,
         "fem": FemSettings, "postbuckling": PostbucklingSettings, "which_branch": WhichBranchSettings,
         "numerics": Numerics}


@dataclass(frozen=True)
class Scene:
    """One case: geometry, material, loading, what is asked and how to compute it."""

    geometry: Geometry
    material: Material = field(default_factory=Material)
    loading: Loading = field(default_factory=Loading)
    asks: tuple[str, ...] = ("fundamental",)
    stability: StabilitySettings = field(default_factory=StabilitySettings)
    fem: FemSettings = field(default_factory=FemSettings)
    postbuckling: PostbucklingSettings = field(default_factory=PostbucklingSettings)
    which_branch: WhichBranchSettings = field(default_factory=WhichBranchSettings)
    numerics: Numerics = field(default_factory=Numerics)
    name: str = ""

    def __post_init__(self) -> None:
        asks = tuple(self.asks) if not isinstance(self.asks, str) else (self.asks,)
        for ask in asks:
            _choice("request", ask, ASKS)
        object.__setattr__(self, "asks", tuple(dict.fromkeys(asks)))
        if not self.geometry.has_de_layer and (self.loading.V != 0.0 or self.loading.control == "V"):
            raise InputError("a voltage needs a DE layer: t^d = 1 is the elastic monolayer, set V̄ = 0 and control P")
        if "postbuckling" in self.asks and self.loading.control != "P":
            raise InputError("post-buckling branches are followed in P̄ (Section 5.3): the loading control must be P")
        if "which_branch" in self.asks and (self.fem.model != "3d" or self.loading.control != "P"):
            raise InputError("which branch is asked of the 3D model along a pressure-controlled path: set "
                             "fem.model = '3d' and loading.control = 'P'")
        counted = self.postbuckling.controls
        if "Q" in counted and not self.has_electric_field:
            raise InputError("a charge-control count needs a DE layer and a voltage (V̄ != 0)")
        if "gas" in counted and self.loading.side != "extension":
            raise InputError("a gas cannot pull: the gas-control count needs P̄ >= 0, the extension side")
        ld = self.loading
        if not self.geometry.has_de_layer and (ld.charge != 0.0 or ld.control == "Q" or ld.breakdown is not None):
            raise InputError("a charge or a breakdown field needs a DE layer: t^d = 1 is the elastic monolayer")
        if self.needs_finite_elements and ld.bordering and (
                len(ld.bordering) > 1 or self.fem.model != "axisymmetric" or "postbuckling" in self.asks):
            raise InputError("the finite-element paths step P̄ at fixed V̄ or V̄ at fixed P̄, and (the axisymmetric "
                             "detection, the fem ask) Q̄ at fixed P̄, the gas amount or the volume at fixed V̄, or P̄ "
                             "at a fixed charge, V̄ at a fixed gas amount: a path with two such controls, in the 3D "
                             "model or along post-buckling branches is not built")

    # --- which physics is present -------------------------------------------------------------
    @property
    def has_de_layer(self) -> bool:
        return self.geometry.has_de_layer

    @property
    def has_elastic_layer(self) -> bool:
        return self.geometry.has_elastic_layer

    @property
    def has_electric_field(self) -> bool:
        """An electric problem exists only in a DE layer under a voltage or a charge (or a path that steps one)."""
        ld = self.loading
        return self.has_de_layer and (ld.V != 0.0 or ld.charge != 0.0 or ld.control in ("V", "Q"))

    @property
    def needs_finite_elements(self) -> bool:
        return bool({"fem", "postbuckling", "which_branch"} & set(self.asks))

    def replace(self, **changes: Any) -> "Scene":
        """A copy with some parts replaced (validated again).  A part may be given as a dict of the fields that
        change: `scene.replace(loading={"side": "compression"})`."""
        for key, value in list(changes.items()):
            if key in PARTS and isinstance(value, Mapping):
                changes[key] = dataclasses.replace(getattr(self, key), **value)
        return dataclasses.replace(self, **changes)

    def part(self, *names: str) -> dict[str, Any]:
        """The named parts as plain data: what a computation that depends on them is keyed on."""
        d = self.to_dict()
        return {name: d[name] for name in names}

    # --- serialisation --------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        def plain(x: Any) -> Any:
            if isinstance(x, float) and math.isinf(x):
                return "inf"
            if isinstance(x, tuple):
                return [plain(v) for v in x]
            return x

        out: dict[str, Any] = {"name": self.name, "asks": list(self.asks)}
        for part in PARTS:
            d = dataclasses.asdict(getattr(self, part))
            out[part] = {k: plain(v) for k, v in d.items() if v is not None}
        for name in ("modes", "beyond"):
            out["stability"][name] = modes_text(self.stability.__dict__[name])
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Scene":
        if not isinstance(data, Mapping):
            raise InputError(f"a scene is a table of sections, got {type(data).__name__}")
        unknown = set(data) - set(PARTS) - {"name", "asks"}
        if unknown:
            raise InputError(f"unknown scene section(s): {', '.join(sorted(unknown))}")
        asks = data.get("asks", ("fundamental",))
        kwargs: dict[str, Any] = {"name": str(data.get("name", "")),
                                  "asks": (asks,) if isinstance(asks, str) else tuple(asks)}
        if "geometry" not in data:
            raise InputError("a scene needs a [geometry] section with td and te")
        for key, kind in PARTS.items():
            if key not in data:
                continue
            if not isinstance(data[key], Mapping):
                raise InputError(f"[{key}] must be a table of options")
            section = dict(data[key])
            names = {f.name for f in dataclasses.fields(kind)}
            bad = set(section) - names
            if bad:
                raise InputError(f"unknown option(s) in [{key}]: {', '.join(sorted(bad))}")
            for k, v in section.items():
                if v == "inf":
                    section[k] = math.inf
                elif isinstance(v, list):
                    section[k] = tuple(v)
            try:
                kwargs[key] = kind(**section)
            except TypeError as err:
                raise InputError(f"[{key}]: {err}") from None
        return cls(**kwargs)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def _parsed(cls, text: str, loads, error, language: str) -> "Scene":
        try:
            return cls.from_dict(loads(text))
        except error as err:
            raise InputError(f"scene is not valid {language}: {err}") from None

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        return cls._parsed(text, json.loads, json.JSONDecodeError, "JSON")

    def to_toml(self) -> str:
        def value(v: Any) -> str:
            if isinstance(v, bool):
                return "true" if v else "false"
            if isinstance(v, (int, float)):
                return repr(v)
            if isinstance(v, list):
                return "[" + ", ".join(value(x) for x in v) + "]"
            return json.dumps(v)

        d = self.to_dict()
        lines = [f"name = {value(d.pop('name'))}", f"asks = {value(d.pop('asks'))}"]
        for section, entries in d.items():
            lines.append(f"\n[{section}]")
            lines += [f"{k} = {value(v)}" for k, v in entries.items()]
        return "\n".join(lines) + "\n"

    @classmethod
    def from_toml(cls, text: str) -> "Scene":
        return cls._parsed(text, tomllib.loads, tomllib.TOMLDecodeError, "TOML")

    @classmethod
    def load(cls, path: str) -> "Scene":
        """Read a scene from a .toml or .json file."""
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as err:
            raise InputError(f"cannot read the scene {path}: {err.strerror}") from None
        return cls.from_toml(text) if str(path).endswith(".toml") else cls.from_json(text)


def default(part: type, name: str) -> Any:
    """The default of one field of a scene part (for front-ends that show or fill in defaults)."""
    f = {f.name: f for f in dataclasses.fields(part)}[name]
    return f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
