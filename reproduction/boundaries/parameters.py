"""A scene parameter as a lens on the scene: its name resolved once (`parameter`) to an object that reads it
(`get`), sets it (`set`, a new validated scene), knows its open interval (`bounds`) and whether it is continued in
its logarithm (`log`: the moduli, over decades), with the coordinate u (ln p or p) the traces step in."""

from __future__ import annotations

import math
from dataclasses import dataclass

from reproduction.errors import InputError
from reproduction.scene import MU_RATIO_RANGE, Scene


@dataclass(frozen=True)
class Parameter:
    """The scene fields `fields` of part `part` (one value for all of them), on the command line as `flag`.
    `load`: a load of the loading, which can be set only where it is the fixed one (V̄ under pressure control,
    P̄ under voltage control), not where it is stepped along the path."""

    name: str
    flag: str
    part: str
    fields: tuple[str, ...]
    bounds: tuple[float, float]
    log: bool = False
    load: bool = False

    def get(self, scene: Scene) -> float:
        """The value in the scene."""
        part = getattr(scene, self.part)
        values = [getattr(part, f) for f in self.fields]
        if any(v != values[0] for v in values[1:]):
            raise InputError(f"{self.name}: {' and '.join(self.fields)} differ in this scene; the parameter "
                             f"{self.name} sets {'both' if len(self.fields) == 2 else 'all'}")
        return values[0]

    def set(self, scene: Scene, value: float) -> Scene:
        """The scene with the parameter set to `value` (validated like any scene: a value outside the parameter's
        range is an InputError)."""
        if self.stepped(scene):
            raise InputError(f"{self.name} is stepped along this path (control {scene.loading.control}): trace the "
                             "fixed load instead (V̄ under pressure control, P̄ under voltage control)")
        value = float(value)
        return scene.replace(**{self.part: {f: value for f in self.fields}})

    def stepped(self, scene: Scene) -> bool:
        """A load stepped along the scene's path (not a parameter of its family of paths)."""
        return self.load and (self.name == "V") != (scene.loading.control == "P")

    def check(self, scene: Scene) -> None:
        """InputError unless the parameter can be read and set in this scene."""
        self.set(scene, self.get(scene))

    def value(self, u: float) -> float:
        """The value at coordinate u."""
        return math.exp(u) if self.log else float(u)

    def coordinate(self, value: float) -> float:
        """The coordinate of a value: ln p for a log-scaled parameter, p otherwise."""
        if self.log:
            if not value > 0.0:
                raise InputError(f"{self.name} = {value} must be positive (a modulus)")
            return math.log(value)
        return float(value)


#: Every parameter a boundary can be traced in or a sensitivity taken to (the Gent parameter G^d = G^e only the
#: latter).
LENSES = {lens.name: lens for lens in (
    Parameter("te", "te", "geometry", ("te",), (0.0, 1.0)),
    Parameter("td", "td", "geometry", ("td",), (0.0, 1.0)),
    Parameter("mu_ratio", "mu-ratio", "material", ("mu_ratio",), MU_RATIO_RANGE, log=True),
    Parameter("V", "V", "loading", ("V",), (0.0, math.inf), load=True),
    Parameter("P", "P", "loading", ("P",), (-math.inf, math.inf), load=True),
    Parameter("gent", "gent", "material", ("Gd", "Ge"), (0.0, math.inf), log=True),
)}
#: Parameters a sensitivity is taken to.
SENSITIVITY_PARAMETERS = tuple(LENSES)
#: Parameters a boundary can be traced in, and how each is written on the command line.
PARAMETERS = {name: lens.flag for name, lens in LENSES.items() if name != "gent"}
#: Parameters continued in ln p.
LOG_SCALED = tuple(name for name, lens in LENSES.items() if lens.log)


def parameter(name: str) -> Parameter:
    """The lens of parameter `name`."""
    if name not in LENSES:
        raise InputError(f"unknown parameter {name!r}: expected one of {', '.join(SENSITIVITY_PARAMETERS)}")
    return LENSES[name]


def parameter_value(scene: Scene, name: str) -> float:
    """The value of parameter `name` in the scene."""
    return parameter(name).get(scene)


def scene_at(scene: Scene, name: str, value: float) -> Scene:
    """The scene with parameter `name` set to `value` (`Parameter.set`)."""
    return parameter(name).set(scene, value)


def parameter_bounds(name: str) -> tuple[float, float]:
    """The open interval parameter `name` may take (the scene's validation)."""
    return parameter(name).bounds
