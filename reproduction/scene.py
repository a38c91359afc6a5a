"""Scenes: the one description of a case.

A scene holds the geometry (t^d, t^e), the materials (mu^e/mu^d, G^d, G^e), the loads (V̄, P̄ and which of
them is the control parameter of the loading path), what is asked (fundamental curve, limit points, linear
stability, finite elements) and the numerical settings.  It is immutable, validates itself on construction
(raising `InputError` with the parameter and the reason), serialises to and from JSON and TOML, and decides
which physics is present: the solvers read `has_electric_field`, `has_de_layer`, `has_elastic_layer` and
`asks` and compute nothing else.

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

MATERIAL_MODELS = ("gent", "neo-hookean")
CONTROLS = ("P", "V")
ASKS = ("fundamental", "limit_points", "stability", "fem")
SIDES = ("compression", "extension", "both")
# How the coating meets the electrode at r_m in the incremental problem (see docs/incremental.md).
ELECTRICAL_READINGS = ("grounded-interface", "passive-coating")
MESHES = ("coarse", "default", "paper")


def _finite(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if math.isnan(x):
        raise InputError(f"{name} must be a number, got NaN")
    return x


def _choice(name: str, value: Any, options: tuple[str, ...]) -> str:
    if value not in options:
        raise InputError(f"unknown {name} {value!r}: expected one of {', '.join(options)}")
    return value


@dataclass(frozen=True)
class Geometry:
    """Radius ratios t^d = R_i/R_m of the DE layer and t^e = R_m/R_o of the elastic layer, R_o = 1."""

    td: float
    te: float

    def __post_init__(self) -> None:
        for name in ("td", "te"):
            t = _finite(f"radius ratio t^{name[1]}", getattr(self, name))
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


@dataclass(frozen=True)
class Material:
    """Gent solids (eq. energy): shear modulus ratio mu^e/mu^d (mu^d = 1) and stiffening parameters G^d, G^e.

    `model="neo-hookean"` is the limit G -> infinity of both layers; `Gd` or `Ge` may also be `math.inf`
    individually.
    """

    mu_ratio: float = 1.0
    Gd: float = 97.2
    Ge: float = 97.2
    model: str = "gent"

    def __post_init__(self) -> None:
        _choice("material model", self.model, MATERIAL_MODELS)
        mu = _finite("modulus ratio mu^e/mu^d", self.mu_ratio)
        if not 0.0 < mu < math.inf:
            raise InputError(f"modulus ratio mu^e/mu^d = {mu} must be positive and finite")
        object.__setattr__(self, "mu_ratio", mu)
        for name in ("Gd", "Ge"):
            G = math.inf if self.model == "neo-hookean" else _finite(f"Gent parameter {name}", getattr(self, name))
            if not G > 0.0:
                raise InputError(f"Gent parameter {name} = {G} must be positive (it bounds I_1 - 3)")
            object.__setattr__(self, name, G)

    @classmethod
    def neo_hookean(cls, mu_ratio: float = 1.0) -> "Material":
        return cls(mu_ratio=mu_ratio, model="neo-hookean")


@dataclass(frozen=True)
class Loading:
    """The loading path: the control parameter is stepped, the other load is held fixed.

    control = "P": pressure-controlled at fixed V̄ (the value `V`); control = "V": voltage-controlled at
    fixed P̄ (the value `P`).  `lambda_range` bounds the inner stretch along the path (None: the whole range
    the material allows).
    """

    control: str = "P"
    V: float = 0.0
    P: float = 0.0
    lambda_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        _choice("control parameter", self.control, CONTROLS)
        V = _finite("voltage V̄", self.V)
        if V < 0.0:
            raise InputError(f"voltage V̄ = {V} must be >= 0 (the response is even in V̄)")
        object.__setattr__(self, "V", V)
        object.__setattr__(self, "P", _finite("pressure P̄", self.P))
        if self.lambda_range is not None:
            lo, hi = (_finite("lambda_range", x) for x in self.lambda_range)
            if not 0.0 < lo < hi:
                raise InputError(f"lambda_range = ({lo}, {hi}) must satisfy 0 < min < max")
            object.__setattr__(self, "lambda_range", (lo, hi))


@dataclass(frozen=True)
class StabilitySettings:
    """Linear stability (Section 3): modes searched, side of the path, electrical interface reading."""

    modes: tuple[int, ...] = tuple(range(1, 61))
    side: str = "both"
    electrical: str = "grounded-interface"
    rtol: float = 1e-10

    def __post_init__(self) -> None:
        modes = tuple(int(m) for m in self.modes)
        if not modes or min(modes) < 1:
            raise InputError(f"modes {modes} must be integers >= 1 (m = 0 is the radially symmetric increment)")
        object.__setattr__(self, "modes", modes)
        _choice("side", self.side, SIDES)
        _choice("electrical reading", self.electrical, ELECTRICAL_READINGS)
        if not 0.0 < _finite("rtol", self.rtol) < 1.0:
            raise InputError(f"rtol = {self.rtol} must lie in (0, 1)")


@dataclass(frozen=True)
class FemSettings:
    """Finite elements (Section 5): mesh density and bulk modulus ratio K/mu."""

    mesh: str = "default"
    K: float = 1e3

    def __post_init__(self) -> None:
        _choice("mesh", self.mesh, MESHES)
        if not _finite("K/mu", self.K) > 0.0:
            raise InputError(f"K/mu = {self.K} must be positive")


@dataclass(frozen=True)
class Numerics:
    """Quadrature of the radially symmetric solution (Gauss-Legendre points per layer)."""

    quadrature_points: int = 48

    def __post_init__(self) -> None:
        if int(self.quadrature_points) < 2:
            raise InputError(f"quadrature_points = {self.quadrature_points} must be >= 2")


@dataclass(frozen=True)
class Scene:
    """One case: geometry, material, loading, what is asked and how to compute it."""

    geometry: Geometry
    material: Material = field(default_factory=Material)
    loading: Loading = field(default_factory=Loading)
    asks: tuple[str, ...] = ("fundamental",)
    stability: StabilitySettings = field(default_factory=StabilitySettings)
    fem: FemSettings = field(default_factory=FemSettings)
    numerics: Numerics = field(default_factory=Numerics)
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "asks", tuple(self.asks))
        for ask in self.asks:
            _choice("request", ask, ASKS)
        if not self.geometry.has_de_layer and (self.loading.V != 0.0 or self.loading.control == "V"):
            raise InputError("a voltage needs a DE layer: t^d = 1 is the elastic monolayer, set V̄ = 0 and control P")

    # --- which physics is present -------------------------------------------------------------
    @property
    def has_de_layer(self) -> bool:
        return self.geometry.has_de_layer

    @property
    def has_elastic_layer(self) -> bool:
        return self.geometry.has_elastic_layer

    @property
    def has_electric_field(self) -> bool:
        """An electric problem exists only in a DE layer under a voltage (or a voltage-controlled path)."""
        return self.has_de_layer and (self.loading.V != 0.0 or self.loading.control == "V")

    @property
    def needs_finite_elements(self) -> bool:
        return "fem" in self.asks

    def replace(self, **changes: Any) -> "Scene":
        """A copy with some top-level parts replaced (validated again)."""
        return dataclasses.replace(self, **changes)

    # --- serialisation --------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        def plain(x: Any) -> Any:
            if isinstance(x, float) and math.isinf(x):
                return "inf"
            if isinstance(x, tuple):
                return [plain(v) for v in x]
            return x

        out: dict[str, Any] = {"name": self.name, "asks": list(self.asks)}
        for part in ("geometry", "material", "loading", "stability", "fem", "numerics"):
            d = dataclasses.asdict(getattr(self, part))
            out[part] = {k: plain(v) for k, v in d.items() if v is not None}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Scene":
        parts = {"geometry": Geometry, "material": Material, "loading": Loading, "stability": StabilitySettings,
                 "fem": FemSettings, "numerics": Numerics}
        unknown = set(data) - set(parts) - {"name", "asks"}
        if unknown:
            raise InputError(f"unknown scene section(s): {', '.join(sorted(unknown))}")
        kwargs: dict[str, Any] = {"name": str(data.get("name", "")), "asks": tuple(data.get("asks", ("fundamental",)))}
        if "geometry" not in data:
            raise InputError("a scene needs a [geometry] section with td and te")
        for key, kind in parts.items():
            if key not in data:
                continue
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
        with open(path, encoding="utf-8") as f:
            text = f.read()
        return cls.from_toml(text) if path.endswith(".toml") else cls.from_json(text)
