"""The viscoelastic part of a scene's material, `[material.viscous]`, and the load history, `[loading] history`
(docs/viscoelastic.md).

`branches = [{mu = 2.0, tau = 1.0}, ...]`: the Maxwell branches of the DE layer, moduli as ratios to the layer's
equilibrium modulus μ^d, relaxation times in seconds; `coating_branches` the same for the elastic layer (ratios to
μ^e); `preset`: a published VHB 4910 set instead of `branches` (`PRESETS`, converted once from physical units);
`tol`: the local tolerance of the time integration; `quadrature`: Gauss points per layer; `modes`: the modes m >= 1
whose first bifurcation of the instantaneous state the history ask watches; `solver`: "radial" (the radial solution
in time, default) or "fem" (the axisymmetric finite elements of `[fem]`: its mesh and K/mu).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from reproduction.errors import InputError
from reproduction.scene.checks import number
from reproduction.scene.schema import quote

__all__ = ["Preset", "PRESETS", "HISTORY_SOLVERS", "ViscousSettings", "viscous_settings", "history_points"]

#: How the history ask integrates: the radial solution in time, or the axisymmetric finite elements.
HISTORY_SOLVERS = ("radial", "fem")


@dataclass(frozen=True)
class Preset:
    """A published parameter set: the equilibrium modulus and the branches (μ_k, τ_k) in kPa and seconds."""

    mu: float
    branches: tuple
    source: str
    verified: bool = False

    def ratios(self) -> tuple:
        """The branches in project units: (μ_k/μ, τ_k)."""
        return tuple((mu_k / self.mu, tau) for mu_k, tau in self.branches)


#: VHB 4910.  Numbers as listed in the project's notes (read from public code citing the papers); not yet checked
#: against the papers themselves (`verified = False`: the history answer says so).  Both papers use other
#: equilibrium springs (Arruda-Boyce with λ_L = 5.99; neo-Hookean): only the moduli are taken here.
PRESETS = {
    "vhb4910-wang2016": Preset(15.36, ((26.06, 0.607), (26.53, 6.56), (10.83, 61.25)),
                               "Wang, Decker, Henann & Chester, J. Mech. Phys. Solids (2016); Arruda-Boyce springs "
                               "(lambda_L = 5.99, matching Gent G = 3(lambda_L^2 - 1) = 104.6)"),
    "vhb4910-hossain2012": Preset(13.7, ((31.5, 10.7), (56.4, 0.82), (19.8, 500.0)),
                                  "Hossain, Vu & Steinmann, Comput. Mater. Sci. 59, 65 (2012); neo-Hookean springs"),
}


def _branches(name: str, value: Any) -> tuple:
    """((mu, tau), ...) from a list of {mu, tau} tables or [mu, tau] pairs, each checked."""
    if value is None:
        return ()
    if not isinstance(value, (list, tuple)):
        raise InputError(f"[material.viscous] {name} must be a list of {{mu = ..., tau = ...}}, got {quote(value)}")
    out = []
    for item in value:
        if isinstance(item, Mapping):
            if set(item) != {"mu", "tau"}:
                raise InputError(f"[material.viscous] {name}: a branch is {{mu = ..., tau = ...}}, got keys "
                                 f"{sorted(item)}")
            mu, tau = item["mu"], item["tau"]
        elif isinstance(item, (list, tuple)) and len(item) == 2:
            mu, tau = item
        else:
            raise InputError(f"[material.viscous] {name}: a branch is {{mu = ..., tau = ...}}, got {quote(item)}")
        mu = number(f"[material.viscous] {name} mu", mu)
        tau = number(f"[material.viscous] {name} tau", tau)
        if mu < 0.0:
            raise InputError(f"[material.viscous] {name} mu = {mu} must be >= 0 (a ratio to the layer's modulus)")
        if not tau > 0.0:
            raise InputError(f"[material.viscous] {name} tau = {tau} s must be positive")
        out.append((mu, tau))
    return tuple(out)


@dataclass(frozen=True)
class ViscousSettings:
    """`[material.viscous]` (the module docstring)."""

    branches: tuple = ()
    coating_branches: tuple = ()
    preset: str | None = None
    tol: float = 1e-6
    quadrature: int = 16
    modes: tuple = ()
    solver: str = "radial"

    def __post_init__(self) -> None:
        if self.solver not in HISTORY_SOLVERS:
            raise InputError(f"[material.viscous] solver = {quote(self.solver)}: expected one of "
                             f"{', '.join(HISTORY_SOLVERS)}")
        if self.preset is not None:
            if self.preset not in PRESETS:
                raise InputError(f"unknown [material.viscous] preset {quote(self.preset)}: expected one of "
                                 f"{', '.join(PRESETS)}")
            if self.branches:
                raise InputError("[material.viscous] give branches or a preset, not both")
            object.__setattr__(self, "branches", PRESETS[self.preset].ratios())
        object.__setattr__(self, "branches", _branches("branches", self.branches))
        object.__setattr__(self, "coating_branches", _branches("coating_branches", self.coating_branches))
        tol = number("[material.viscous] tol", self.tol)
        if not 0.0 < tol < 0.1:
            raise InputError(f"[material.viscous] tol = {tol} must be in (0, 0.1)")
        object.__setattr__(self, "tol", tol)
        q = self.quadrature
        if isinstance(q, bool) or not isinstance(q, int) or not 2 <= q <= 200:
            raise InputError(f"[material.viscous] quadrature = {quote(q)} must be an integer in [2, 200]")
        modes = self.modes if isinstance(self.modes, (list, tuple)) else (self.modes,)
        if not all(isinstance(m, int) and not isinstance(m, bool) and 1 <= m <= 2000 for m in modes):
            raise InputError(f"[material.viscous] modes = {quote(self.modes)} must be integers in 1..2000")
        object.__setattr__(self, "modes", tuple(modes))


def viscous_settings(value: Any) -> ViscousSettings | None:
    """`Material.viscous` from a table (a scene file) or ViscousSettings; None stays None."""
    if value is None or isinstance(value, ViscousSettings):
        return value
    if not isinstance(value, Mapping):
        raise InputError(f"[material.viscous] must be a table of options, got {quote(value)}")
    known = {"branches", "coating_branches", "preset", "tol", "quadrature", "modes", "solver"}
    for key in value:
        if key not in known:
            raise InputError(f"unknown option [material.viscous] {quote(key)}: expected one of "
                             f"{', '.join(sorted(known))}")
    return ViscousSettings(**value)


def history_points(value: Any) -> tuple | None:
    """`Loading.history`: ((t0, v0), (t1, v1), ...), at least two points, finite, times strictly increasing."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple)) or len(value) < 2 or not all(
            isinstance(p, (list, tuple)) and len(p) == 2 for p in value):
        raise InputError(f"[loading] history must be a list of at least two [t, value] pairs, got {quote(value)}")
    points = tuple((number("[loading] history time", t), number("[loading] history value", v)) for t, v in value)
    times = [t for t, _ in points]
    if any(b <= a for a, b in zip(times, times[1:])):
        raise InputError(f"[loading] history times {times} must be strictly increasing")
    if not all(math.isfinite(t) for t in times):
        raise InputError("[loading] history times must be finite")
    return points
