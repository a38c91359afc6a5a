"""The typed schema of scene files: each field's kind, domain and unit, declared once.

`SCHEMA[section][field]` is a `Field`.  `plain_section` checks the plain data of one section (what TOML, JSON or
the command line give) against it before the part is built: a value of the wrong kind (a string where a number
belongs, a list where one value belongs, null where a value is required) is refused naming the field and the rule.
`check_domain` checks a built part against the domains (called by each part's `__post_init__`, so that a scene built
in Python is held to the same bounds).  The domains are where the solvers hold (docs/scenes.md, "Domains").

To add a field: add it to the part's dataclass (`parts.py` or `settings.py`) and a `Field` to its section here
(`tests/scene/test_scene.py` checks that both agree and that docs/scenes.md has its row).  To add a section: add the
dataclass to `case.PARTS` and its table of `Field`s to `SCHEMA`.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any

from reproduction.errors import InputError

__all__ = ["Field", "SCHEMA", "quote", "nearest", "plain_value", "plain_section", "check_domain", "domain_text",
           "LOAD_BOUND", "THICKNESS_MIN", "PARAMETER_FIELDS", "check_parameter", "parameter_domains_text"]

#: Longest quotation of a refused value in a message.
QUOTE = 40
#: |load| above which V̄^2, Q̄^2 or the pressure overflow the radial integrals (V̄ = 1e308 overflows).
LOAD_BOUND = 1e6
#: The thinnest radius ratio: below, the cavity is under 1e-3 of its layer's radius and R^-3 spans 9 decades across
#: the wall (t^d = 1e-300 divides by zero, t^e = 1e-300 gives NaN).
THICKNESS_MIN = 1e-3


def quote(value: Any) -> str:
    """A short quotation of a value: its repr cut at 40 characters."""
    try:
        text = repr(value)
    except ValueError:  # an integer too long to print
        return "an integer of more than 4300 digits"
    return text if len(text) <= QUOTE else text[:QUOTE] + f"... ({len(text)} characters)"


def nearest(word: str, options) -> str:
    """`; did you mean X?` for the option nearest to `word`, or nothing."""
    close = difflib.get_close_matches(str(word), list(options), n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(options)}"


@dataclass(frozen=True)
class Field:
    """One scene field.  `kind`: "number", "integer", "text", "bool", "modes" (a range "1-11" or a list of modes),
    "pair" ([min, max]), "texts", "integers", "numbers" (a list or one value), "span" ("NAME=A:B").
    `optional`: null/absent means "none".  `low`, `high`: the closed domain of a number, integer or of every element
    of a list (`open`: "low", "high" or "both" ends excluded), with `why` the reason (what a solver does beyond it);
    `inf`: infinity ("inf") is meaningful.  `domain`: the domain stated in words where it is another field's (the
    values of a traced or designed parameter: `check_parameter`, called by the part)."""

    kind: str
    unit: str = "1"
    optional: bool = False
    low: float | None = None
    high: float | None = None
    why: str = ""
    inf: bool = False
    required: bool = False
    #: the ends excluded from the domain: "low", "high" or "both"
    open: str = ""
    #: the reason for the upper end, where it differs from the lower end's (`why`)
    why_high: str = ""
    #: the domain in words, where it is that of the parameter another field names
    domain: str = ""


def _n(low=None, high=None, why="", unit="1", optional=False, inf=False, required=False, open="",
       why_high="") -> Field:
    return Field("number", unit, optional, low, high, why, inf, required, open, why_high)


def _i(low=None, high=None, why="", optional=False) -> Field:
    return Field("integer", "1", optional, low, high, why)


TEXT, BOOL = Field("text"), Field("bool")
GENT_LOW = "below, the stretch range is narrower than the solvers' tolerance (G = 1e-300 does not converge)"
GENT_HIGH = "above, the stretch limits are not found: write \"inf\" (neo-Hookean: G = 1e6 differs by 2e-6 in λ_i)"
WHY_LOAD = "beyond it the squared loads overflow the radial integrals"
LOAD = dict(low=-LOAD_BOUND, high=LOAD_BOUND, why=WHY_LOAD)
#: a load >= 0 (the response is even in it) or > 0 (an amount, a volume, a field)
EVEN = dict(low=0.0, high=LOAD_BOUND, why="a magnitude (the response is even in V̄ and Q̄; a reservoir is a volume)",
            why_high=WHY_LOAD)
AMOUNT = dict(low=0.0, high=LOAD_BOUND, why="an amount, a volume or a field, positive", why_high=WHY_LOAD, open="low")
STEPS = "a run of more steps than this takes hours: split it"
STRETCH = dict(low=1e-3, high=1e3, why="a stretch beyond [1e-3, 1e3] is outside every material's range here")
RATIO_HIGH = "a radius ratio is at most 1 (1: no such layer)"
SPAN_DOMAIN = "NAME=A:B, A and B in NAME's domain"

SCHEMA: dict[str, dict[str, Field]] = {
    "geometry": {
        "td": _n(THICKNESS_MIN, 1.0, "below, the radial integrals lose precision (t^d = 1e-300 divides by zero)",
                 required=True, why_high=RATIO_HIGH),
        "te": _n(THICKNESS_MIN, 1.0, "below, the radial integrals lose precision (t^e = 1e-300 gives NaN)",
                 required=True, why_high=RATIO_HIGH),
    },
    "material": {
        "mu_ratio": _n(1e-6, 1e6, "beyond it one layer is rigid or void to the solvers' precision"),
        "Gd": _n(1e-3, 1e6, GENT_LOW, inf=True, why_high=GENT_HIGH),
        "Ge": _n(1e-3, 1e6, GENT_LOW, inf=True, why_high=GENT_HIGH),
        "model": TEXT,
        "viscous": Field("table", optional=True),
    },
    "loading": {
        "control": TEXT, "side": TEXT,
        "V": _n(**EVEN, unit="√(μ^d/ε) R_o"), "P": _n(**LOAD, unit="μ^d"),
        "lambda_range": Field("pair", optional=True, low=STRETCH["low"], high=STRETCH["high"], why=STRETCH["why"]),
        "lambda_i": _n(**STRETCH, optional=True),
        "Q": _n(**EVEN, optional=True, unit="4π R_o² √(ε μ^d)"),
        "gas_amount": _n(**AMOUNT, optional=True, unit="μ^d 4π R_o³/3"),
        "reservoir": _n(**EVEN, unit="4π R_o³/3"),
        "volume": _n(**AMOUNT, optional=True, unit="4π R_o³/3"),
        "breakdown": _n(**AMOUNT, optional=True, unit="√(μ^d/ε)"),
        "breakdown_exponent": _n(-100.0, 100.0, "beyond, λ_i^k overflows over the stretch range"),
        "history": Field("points", optional=True, low=-LOAD_BOUND, high=LOAD_BOUND, why=WHY_LOAD),
    },
    "stability": {
        "modes": Field("modes"), "beyond": Field("modes"), "electrical": TEXT,
        "xtol": _n(1e-14, 0.1, "the roots cannot be located closer than the rounding of λ_i", open="high",
                   why_high="it is a tolerance in λ_i"),
        "scan_points": _i(3, 10000, "more grid points than this take hours per mode"),
        "steps_per_decay": _n(2.0, 1024.0, "below 2 the critical stretch loses its 4th digit (docs/accuracy.md)",
                              why_high="above 1024 (the reference) the sweep needs GiB of memory"),
    },
    "fem": {
        "model": TEXT, "mesh": TEXT, "solver": TEXT,
        "K": _n(100.0, 1e4, "below, the quasi-incompressibility error (about μ/K) exceeds 0.6% (docs/accuracy.md)",
                why_high="above, the displacement locks (K = 1e6 moves the coarse mesh's first mode from 5 to 4)",
                unit="μ"),
        "ds": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "ds_min": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "ds_max": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "max_steps": _i(1, 100000, STEPS), "max_bifurcations": _i(1, 100, "at most 100 bifurcations"),
        "nev": _i(1, 500, "more eigenpairs than this cost more than the solve"),
        "nev_3d": _i(1, 500, "more eigenpairs than this cost more than the solve"),
        "fields": Field("bool", optional=True),
    },
    "postbuckling": {
        "method": TEXT, "signs": TEXT, "shape": TEXT,
        "delta_A": _n(0.0, 0.01, "an imperfection, small against R_o", unit="R_o", open="both"),
        "A_max": _n(0.0, 10.0, "an amplitude beyond 10 R_o is not a balloon", open="low"),
        "P_min": _n(**LOAD, unit="μ^d"), "P_max": _n(**LOAD, unit="μ^d"),
        "ds": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "ds_min": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "ds_max": _n(1e-12, 1.0, "a step outside [1e-12, 1] is below rounding or leaves the branch"),
        "max_steps": _i(1, 100000, STEPS),
        "lambda_i_min": _n(0.0, 1.0, "the inner surface starts at λ_i = 1", open="low"),
        "pole_gap_min": _n(0.0, 1.0, "the poles start 2 R_o apart", unit="R_o", open="low"),
        "workers": _i(1, 64, "more processes than cores only share them"),
        "controls": Field("texts"), "reservoir": _n(**EVEN, unit="4π R_o³/3"),
    },
    "which_branch": {
        "seeds": Field("integers", low=0, high=2**32 - 1, why="a seed is a 32-bit integer"),
        "types": Field("texts"), "axisymmetric": BOOL,
        "imperfection": _n(0.0, 0.01, "an imperfection, small against R_o", unit="R_o", open="both"),
        "A_end": _n(0.0, 1.0, "the amplitude at which the paths stop", open="both"),
    },
    "numerics": {
        "quadrature_points": _i(32, 2000, "below 32 the pressure loses its 5th digit on a thick wall near the "
                                "Gent limit (below 24 its 4th) and a threshold can move to another mode; above "
                                "2000 nothing is gained"),
        "curve_points": _i(10, 100000, "fewer points miss the limit points; more take hours"),
    },
    "trace": {
        "over": Field("span", optional=True, domain=SPAN_DOMAIN), "side": Field("text", optional=True),
        "curves": Field("texts"), "at": Field("numbers", domain="numbers in the domain of over's parameter (turn: "
                                              "along's)"),
        "checks": _i(2, 1000, "more checks than this take hours"), "follow_beyond": BOOL,
        "along": Field("span", optional=True, domain=SPAN_DOMAIN), "mode": _i(1, 2000, "the modes are 1..2000"),
    },
    "design": {
        "suppress": Field("text", optional=True), "vary": Field("text", optional=True),
        "range": Field("pair", optional=True, domain="[min, max] in vary's domain"),
    },
}

#: The scene field of each parameter a boundary is traced in or designed by: the values of `[trace] over`, `along`
#: and `at` and of `[design] range` are held to that field's domain.
PARAMETER_FIELDS = {"te": ("geometry", "te"), "td": ("geometry", "td"), "mu_ratio": ("material", "mu_ratio"),
                    "V": ("loading", "V"), "P": ("loading", "P")}

KINDS = {"number": "a number", "integer": "an integer", "text": "a string", "bool": "true or false",
         "modes": "a range \"1-11\" or a list of modes [2, 5]", "pair": "a pair [min, max] of numbers",
         "texts": "a list of strings", "integers": "a list of integers", "numbers": "a list of numbers",
         "span": "a string NAME=A:B", "table": "a table", "points": "a list of [t, value] pairs"}


def _refuse(where: str, field: Field, value: Any) -> InputError:
    extra = "; write \"inf\" for infinity" if field.inf and isinstance(value, str) else ""
    return InputError(f"{where} must be {KINDS[field.kind]}, got {quote(value)}{extra}")


def _is_number(v: Any) -> bool:
    """An int or a float (not a bool), within the range of a float."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        float(v)
    except OverflowError:
        return False
    return True


def _scalar(where: str, field: Field, kind: str, value: Any) -> Any:
    if kind in ("number", "integer"):
        if field.inf and value in ("inf", "+inf"):
            return math.inf
        if not _is_number(value) or (kind == "integer" and not float(value).is_integer()):
            raise _refuse(where, field, value)
        return value
    if kind == "text" or kind == "span":
        if not isinstance(value, str):
            raise _refuse(where, field, value)
        return value
    if kind == "bool" and not isinstance(value, bool):
        raise _refuse(where, field, value)
    return value


def plain_value(section: str, name: str, value: Any) -> Any:
    """The plain value of `[section] name` checked for its kind (lists become tuples, "inf" infinity)."""
    field, where = SCHEMA[section][name], f"[{section}] {name}"
    if value is None:
        if field.optional:
            return None
        raise InputError(f"{where} must be {KINDS[field.kind]}, got null")
    if field.kind in ("texts", "integers", "numbers"):
        one = {"texts": "text", "integers": "integer", "numbers": "number"}[field.kind]
        items = value if isinstance(value, (list, tuple)) else [value]
        return tuple(_scalar(where, Field(one), one, v) for v in items)
    if field.kind == "modes":
        if isinstance(value, str):
            return value
        if not isinstance(value, (list, tuple)) or not all(_is_number(v) and float(v).is_integer() for v in value):
            raise _refuse(where, field, value)
        return tuple(value)
    if field.kind == "pair":
        if not isinstance(value, (list, tuple)) or len(value) != 2 or not all(_is_number(v) for v in value):
            raise _refuse(where, field, value)
        return tuple(value)
    return _scalar(where, field, field.kind, value)


def plain_section(section: str, data: Any) -> dict[str, Any]:
    """The keyword arguments of one part from its plain data: known keys, values of the right kind, every
    required field given."""
    if not isinstance(data, dict):
        raise InputError(f"[{section}] must be a table of options, got {quote(data)}")
    fields = SCHEMA[section]
    for key in data:
        if key not in fields:
            raise InputError(f"unknown option [{section}] {quote(key)}{nearest(key, fields)}")
    for key, field in fields.items():
        if field.required and key not in data:
            raise InputError(f"[{section}] {key} is required ({KINDS[field.kind]})")
    return {key: plain_value(section, key, value) for key, value in data.items()}


#: How docs/scenes.md states the domain of a field without a numeric one.
PLAIN_DOMAINS = {"text": "a name", "bool": "true, false", "modes": "m in 1..2000, each once", "pair": "[min, max]",
                 "texts": "names", "integers": "integers", "numbers": "numbers", "span": "NAME=A:B",
                 "table": "[material.viscous]", "points": "[[t, value], ...]"}


def domain_text(section: str, name: str) -> str:
    """The domain of a field as docs/scenes.md states it (its `domain` column)."""
    f = SCHEMA[section][name]
    if f.domain:
        return f.domain
    if f.low is None and f.high is None:
        return PLAIN_DOMAINS.get(f.kind, "")
    text = _interval(f) + (" or inf" if f.inf else "")
    if f.kind == "points":
        return f"{PLAIN_DOMAINS[f.kind]}: t increasing, value in {text}"
    return text if f.kind in ("number", "integer") else f"{PLAIN_DOMAINS[f.kind]} in {text}"


def _interval(f: Field) -> str:
    left = "(" if f.low is None or f.open in ("low", "both") else "["
    right = ")" if f.high is None or f.open in ("high", "both") else "]"
    low = "-∞" if f.low is None else f"{f.low:g}"
    high = "∞" if f.high is None else f"{f.high:g}"
    return f"{left}{low}, {high}{right}"


def _within(where: str, f: Field, x: float) -> None:
    if math.isinf(x) and f.inf:
        return
    below = f.low is not None and (x < f.low or (x == f.low and f.open in ("low", "both")))
    above = f.high is not None and (x > f.high or (x == f.high and f.open in ("high", "both")))
    if below or above:
        raise InputError(f"{where} = {x:g} is outside {_interval(f)}: {f.why_high if above and f.why_high else f.why}")


def check_domain(section: str, part: Any) -> None:
    """Every number of a built part within its field's domain (InputError naming the field and the reason); of a
    list of points [t, value], every value."""
    for name, f in SCHEMA[section].items():
        if f.low is None and f.high is None:
            continue
        value = getattr(part, name)
        values, where = (value if isinstance(value, tuple) else (value,)), f"[{section}] {name}"
        if f.kind == "points":
            values, where = tuple(point[1] for point in value or ()), f"{where} value"
        for x in values:
            if isinstance(x, (int, float)) and not isinstance(x, bool):
                _within(where, f, float(x))


def check_parameter(where: str, name: str, *values: float) -> None:
    """Values of the traced or designed parameter `name` within the domain of its scene field (`PARAMETER_FIELDS`):
    InputError naming `where`, the parameter and the reason.

    Args:
        where: the field that holds the values ("[trace] at").
        name: the parameter (te, td, mu_ratio, V, P).
        values: its values.
    """
    section, field = PARAMETER_FIELDS[name]
    for x in values:
        _within(f"{where}: {name}", SCHEMA[section][field], float(x))


def parameter_domains_text() -> str:
    """The domain of each traced or designed parameter, as docs/scenes.md states it ("te [0.001, 1]; ...")."""
    return "; ".join(f"{name} {domain_text(*field)}" for name, field in PARAMETER_FIELDS.items())
