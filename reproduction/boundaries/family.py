"""The loading paths of a scene on one side as one parameter p varies (`Family`), and the functions whose roots
the traces follow: the bifurcation function g_m(λ_i; p) of each mode (eq. `bifurcation-equation`,
`stability.path_terms`) and, for the key LOAD_KEY, the slope ∂L/∂λ_i of the control load (`load_slope`; its roots are
the limit points, the m = 0 bifurcations)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reproduction.boundaries.parameters import Parameter, parameter
from reproduction.errors import InputError
from reproduction.physics import controls, radial, stability
from reproduction.scene import Scene

#: The key of the loading curve's slope ∂L/∂λ_i among the mode numbers of `Family.terms` (its roots are the
#: limit points, the m = 0 bifurcations).
LOAD_KEY = -1


@dataclass
class Family:
    """The loading paths of a scene on one side as one parameter p varies.  Its functions take the coordinate
    u of p (ln p for the moduli, p itself otherwise: `value`, `coordinate`, those of the parameter's lens
    `parameter`); it counts the states it evaluates."""

    scene: Scene
    side: str
    name: str
    electrical: str = ""
    steps_per_decay: float = 0.0
    evaluations: int = 0
    parameter: Parameter = field(default=None, init=False, repr=False)
    _paths: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.side not in ("compression", "extension") or (self.scene.loading.control == "V"
                                                              and self.side != "extension"):
            raise InputError(f"side {self.side!r}: a path is followed in compression or extension, and a "
                             "voltage-controlled path only inflates (side extension)")
        if not controls.is_paper_control(self.scene.loading):
            raise InputError("tracing follows the paper's paths: pressure control at a fixed voltage or voltage "
                             "control at a fixed pressure (no charge, gas or volume control)")
        self.parameter = parameter(self.name)
        self.parameter.check(self.scene)                                       # traceable in this scene
        self.electrical = self.electrical or self.scene.stability.electrical
        self.steps_per_decay = self.steps_per_decay or self.scene.stability.steps_per_decay

    def value(self, u: float) -> float:
        return self.parameter.value(u)

    def coordinate(self, value: float) -> float:
        return self.parameter.coordinate(value)

    def check(self, *values: float) -> None:
        """InputError unless every value gives a valid scene."""
        for v in values:
            self.at(self.coordinate(v))

    def at(self, u: float) -> Scene:
        return self.parameter.set(self.scene, self.value(u))

    def path(self, u: float) -> stability.LoadingPath:
        """The loading path at coordinate u (kept: the path's start is an equilibrium solve)."""
        key = float(u)
        if key not in self._paths:
            s = self.at(key)
            ld = s.loading
            self._paths[key] = stability.loading_path(s.geometry, s.material, ld.control, ld.fixed, self.side,
                                                      ld.lambda_range, s.numerics.quadrature_points)
        return self._paths[key]

    def probe(self, u: float) -> stability.LoadingPath:
        """The states of the family at coordinate u for given stretches (start and end not needed: not solved)."""
        s = self.at(u)
        return stability.LoadingPath(s.geometry, s.material, s.loading.control, s.loading.fixed, math.nan,
                                     math.nan, s.numerics.quadrature_points)

    @property
    def direction(self) -> float:
        """+1 if λ_i grows along the path (extension), -1 in compression: the first root is the least
        direction * λ_i."""
        return -1.0 if self.side == "compression" else 1.0

    def terms(self, u, lam, key):
        """(sign, log|.|) at coordinates u[k], stretches lam[k] (arrays that broadcast, flattened): of the
        bifurcation function of mode key[k] >= 0 (`stability.path_terms`, one batch), or for key[k] = LOAD_KEY of the
        slope ∂L/∂λ_i of the control load (`load_slope`)."""
        u, lam, key = (np.atleast_1d(a).ravel() for a in np.broadcast_arrays(np.asarray(u, float),
                                                                              np.asarray(lam, float),
                                                                              np.asarray(key)))
        sign, log_abs = np.empty(u.size), np.empty(u.size)
        modes = key >= 0
        if modes.any():
            values, which = np.unique(u[modes], return_inverse=True)
            self.evaluations += int(modes.sum())
            sign[modes], log_abs[modes] = stability.path_terms([self.probe(v) for v in values], which, lam[modes],
                                                               key[modes], self.electrical, self.steps_per_decay)
        for v in np.unique(u[~modes]):
            k = ~modes & (u == v)
            slope = load_slope(self.at(v), lam[k])
            with np.errstate(divide="ignore"):
                sign[k], log_abs[k] = np.sign(slope), np.log(np.abs(slope))
        return sign, log_abs

    def point(self, u: float, lam: float, **extra) -> dict:
        """The record of a traced point: {p, **extra, lambda_i, P, V}."""
        P, V = self.loads(np.array([u]), np.array([lam]))
        return {self.name: self.value(u), **extra, "lambda_i": float(lam), "P": float(P[0]), "V": float(V[0])}

    def loads(self, u, lam) -> tuple[np.ndarray, np.ndarray]:
        """(P̄, V̄) at the stretches lam on the paths at coordinates u."""
        u, lam = np.broadcast_arrays(np.asarray(u, float), np.asarray(lam, float))
        P, V = np.empty(u.shape), np.empty(u.shape)
        for v in np.unique(u):
            k = u == v
            P[k], V[k] = self.probe(v).loads(lam[k])
        return P, V


def load_slope(scene: Scene, lam) -> np.ndarray:
    """∂L/∂λ_i of the control load along the loading curve (P̄ at fixed V̄ under control P, V̄² at fixed P̄ under
    control V; eq. `boundary-condition`), exact to rounding by the complex step."""
    g, mat, ld, n = scene.geometry, scene.material, scene.loading, scene.numerics.quadrature_points
    z = np.asarray(lam, complex) + 1j * 1e-30
    P_mech, c = radial.pressure_terms(z, g, mat, n)
    load = P_mech - ld.V**2 * c if ld.control == "P" else (P_mech - ld.P) / c
    return np.imag(load) / 1e-30
