"""The radially symmetric solution (Section 2.2).

Units: mu^d = 1, epsilon = 1, R_o = 1 (so P = P̄ and the physical voltage is V = V̄ (R_m - R_i)).

Kinematics (eq. deformation_equation): r^3 = R^3 - R_i^3 + r_i^3, hoop stretch lambda = r/R, radial stretch
lambda^-2, and eq. stretch-relationship for lambda_m, lambda_o.

Electrostatics (eqs. max1sphere, connection): r^2 D_r = Q is constant through the DE layer, the nominal
displacement is D_R = lambda^2 D_r = Q/R^2, and for the ideal dielectric W_5 = 1/(2 epsilon) the true field is
E_r = D_r/epsilon.  (The paper's eq. Er-expansion omits the factor lambda^-2 of the W_5 term: from
E_L = dW/dD_L = 2(W_4 + W_5 C + W_6 C^2) D_L and E_r = lambda^2 E_R one gets
E_r = 2(lambda^2 W_4 + lambda^-2 W_5 + lambda^-6 W_6) D_R.)  Hence V = Q (1/r_i - 1/r_m).

Equilibrium (eqs. reduced-balance, boundary-condition): dT_rr/dR = (1/(lambda^2 R)) dW_sph/dlambda at fixed
D_R, with T_rr(r_i) = -P and T_rr(r_o) = 0.  We integrate in R rather than in lambda: the integrand is smooth
(no 1/(1 - lambda^3) factor) and Gauss-Legendre quadrature converges exponentially.  Because Q is linear in V̄,

    P(lambda_i, V̄) = P_mech(lambda_i) - V̄^2 c(lambda_i),

with P_mech the purely elastic pressure and c > 0 the electric coefficient.  Every function below accepts
complex lambda_i so that derivatives d/dlambda_i are taken by the complex step (exact to rounding), which
locates limit points to 1e-12 in lambda_i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
from scipy.optimize import brentq

from reproduction.errors import InputError
from reproduction.scene import Geometry, Material

DEFAULT_QUADRATURE = 48
_COMPLEX_STEP = 1e-30
# Stretch range used where no Gent limit bounds it (neo-Hookean): a bound, not physics.
NEO_HOOKEAN_RANGE = (0.05, 20.0)


# --- constitutive functions (eq. energy) -------------------------------------------------------------
def gent_stiffening(lam, G):
    """Gent factor 1/(1 - (I_1 - 3)/G) with I_1 = 2 lambda^2 + lambda^-4 (eq. invariants); 1 if G = inf."""
    if math.isinf(G):
        return np.ones_like(lam)
    return 1.0 / (1.0 - (2.0 * lam**2 + lam**-4 - 3.0) / G)


def elastic_dW_dlambda(lam, mu, G):
    """dW_sph/dlambda of the Gent solid W = -(mu G/2) ln(1 - (I_1-3)/G): 2 mu (lambda - lambda^-5) f_G."""
    return 2.0 * mu * (lam - lam**-5) * gent_stiffening(lam, G)


def electric_dW_dlambda(lam, D_R):
    """Electric part of dW_sph^d/dlambda at fixed D_R for W = I_5/2 with I_5 = lambda^-4 D_R^2."""
    return -2.0 * lam**-5 * D_R**2


@lru_cache(maxsize=64)
def gent_stretch_limits(G: float) -> tuple[float, float]:
    """The two hoop stretches at which 2 lambda^2 + lambda^-4 - 3 = G (the Gent locking limit)."""
    if math.isinf(G):
        return NEO_HOOKEAN_RANGE
    f = lambda lam: 2.0 * lam**2 + lam**-4 - 3.0 - G
    return brentq(f, 1e-3, 1.0, xtol=1e-15), brentq(f, 1.0, 1e3, xtol=1e-15)


# --- kinematics (eqs. deformation_equation, stretch-relationship) ----------------------------------
def hoop_stretch(R, lambda_i, R_i):
    """lambda(R) = r/R with r^3 = R^3 + R_i^3 (lambda_i^3 - 1)."""
    return (1.0 + (R_i / R) ** 3 * (lambda_i**3 - 1.0)) ** (1.0 / 3.0)


def interface_stretches(lambda_i, geometry: Geometry):
    """(lambda_m, lambda_o) from lambda_i (eq. stretch-relationship)."""
    lambda_m = (1.0 + geometry.td**3 * (lambda_i**3 - 1.0)) ** (1.0 / 3.0)
    lambda_o = (1.0 + geometry.te**3 * (lambda_m**3 - 1.0)) ** (1.0 / 3.0)
    return lambda_m, lambda_o


def charge_per_voltage(lambda_i, geometry: Geometry):
    """q = Q/V̄ with Q = r^2 D_r, from V = Q (1/r_i - 1/r_m) and V = V̄ (R_m - R_i) (eq. connection)."""
    r_i = lambda_i * geometry.R_i
    lambda_m, _ = interface_stretches(lambda_i, geometry)
    r_m = lambda_m * geometry.R_m
    return (geometry.R_m - geometry.R_i) / (1.0 / r_i - 1.0 / r_m)


# --- quadrature ---------------------------------------------------------------------------------------
@lru_cache(maxsize=32)
def legendre_rule(n: int):
    return np.polynomial.legendre.leggauss(n)


def _gauss_nodes(a, b, n):
    """Gauss-Legendre nodes and weights on [a, b]; a, b broadcast, nodes on the last axis."""
    x, w = legendre_rule(n)
    a = np.asarray(a, dtype=float)[..., None]
    b = np.asarray(b, dtype=float)[..., None]
    half = 0.5 * (b - a)
    return a + half * (x + 1.0), half * w


def pressure_terms(lambda_i, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE):
    """(P_mech, c) with P = P_mech - V̄^2 c (eq. boundary-condition written as an integral over R).

    lambda_i may be a complex array (complex-step derivatives); the result has its shape.
    """
    lambda_i = np.asarray(lambda_i)
    shape = lambda_i.shape
    lam_i = lambda_i.reshape(-1, 1)
    P_mech = np.zeros(lam_i.shape[0], dtype=lam_i.dtype)
    c = np.zeros_like(P_mech)
    g = geometry
    if g.has_de_layer:
        R, w = _gauss_nodes(g.R_i, g.R_m, n)
        lam = hoop_stretch(R, lam_i, g.R_i)
        P_mech = P_mech + np.sum(w * elastic_dW_dlambda(lam, 1.0, material.Gd) / (lam**2 * R), axis=-1)
        D_R = charge_per_voltage(lam_i, g) / R**2
        c = c - np.sum(w * electric_dW_dlambda(lam, D_R) / (lam**2 * R), axis=-1)
    if g.has_elastic_layer:
        R, w = _gauss_nodes(g.R_m, g.R_o, n)
        lam = hoop_stretch(R, lam_i, g.R_i)
        P_mech = P_mech + np.sum(w * elastic_dW_dlambda(lam, material.mu_ratio, material.Ge) / (lam**2 * R), axis=-1)
    return P_mech.reshape(shape), c.reshape(shape)


def charge_terms(lambda_i, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE):
    """(P_mech, c_Q) with P = P_mech - Q̄^2 c_Q at the charge Q̄ = r^2 D_r (eq. boundary-condition at fixed
    charge): Q̄ = V̄ q with q = `charge_per_voltage`, so c_Q = c / q^2.  Complex lambda_i as in `pressure_terms`;
    c_Q = 0 without a DE layer."""
    P_mech, c = pressure_terms(lambda_i, geometry, material, n)
    if not geometry.has_de_layer:
        return P_mech, c
    return P_mech, c / charge_per_voltage(np.asarray(lambda_i), geometry) ** 2


def stretch_window(scene) -> tuple[float, float]:
    """The open interval of lambda_i of a scene's curves and paths: the material's range (`stretch_range`), within
    the scene's `loading.lambda_range`."""
    return stretch_range(scene.geometry, scene.material, scene.loading.lambda_range)


def stretch_range(geometry: Geometry, material: Material, lambda_range=None) -> tuple[float, float]:
    """Open interval of lambda_i the materials allow (Gent locking of the most strained fibre of each layer),
    within `lambda_range` if given (a scene's bounds; InputError if nothing is left)."""
    if lambda_range is not None:
        lo, hi = stretch_range(geometry, material)
        lo, hi = max(lo, lambda_range[0]), min(hi, lambda_range[1])
        if not lo < hi:
            raise InputError(f"lambda_range {tuple(lambda_range)} leaves no admissible stretch (the material allows "
                             f"{stretch_range(geometry, material)})")
        return lo, hi
    lo, hi = NEO_HOOKEAN_RANGE
    if geometry.has_de_layer:
        lo_d, hi_d = gent_stretch_limits(material.Gd)
        lo, hi = max(lo, lo_d), min(hi, hi_d)
    if geometry.has_elastic_layer:
        # The elastic layer's most strained fibre is at R_m: map its limits on lambda_m back to lambda_i.
        to_inner = lambda lam_m: ((1.0 + (lam_m**3 - 1.0) / geometry.td**3) ** (1.0 / 3.0)
                                  if lam_m**3 - 1.0 > -geometry.td**3 else 0.0)
        lo_e, hi_e = gent_stretch_limits(material.Ge)
        lo, hi = max(lo, to_inner(lo_e)), min(hi, to_inner(hi_e))
    return lo, hi


def check_stretch(lambda_i, geometry: Geometry, material: Material) -> None:
    lo, hi = stretch_range(geometry, material)
    lam = np.real(np.asarray(lambda_i))
    if np.any(~np.isfinite(lam)) or np.any(lam <= lo) or np.any(lam >= hi):
        raise InputError(
            f"inner stretch lambda_i = {lam} is outside the admissible range ({lo:.6g}, {hi:.6g}) "
            "(Gent locking limit, or the bound used for a neo-Hookean material)")


# --- the three questions of the foundation issue ---------------------------------------------------
def cavity_volume(lambda_i, geometry: Geometry):
    """v̄_cav = (r_i/R_o)^3 = (λ_i R_i)^3, the cavity volume in units of 4π R_o^3/3 (real or complex λ_i)."""
    return (np.asarray(lambda_i) * geometry.R_i) ** 3


def pressure(lambda_i, V, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE):
    """P̄ at the inner stretch lambda_i under the voltage V̄ (eq. boundary-condition)."""
    check_stretch(lambda_i, geometry, material)
    P_mech, c = pressure_terms(lambda_i, geometry, material, n)
    return P_mech - V**2 * c


def voltage(lambda_i, P, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE):
    """V̄ >= 0 holding the inner stretch lambda_i under the pressure P̄ (inverse of `pressure` in V̄)."""
    check_stretch(lambda_i, geometry, material)
    if not geometry.has_de_layer:
        raise InputError("an elastic monolayer (t^d = 1) has no voltage to solve for")
    P_mech, c = pressure_terms(lambda_i, geometry, material, n)
    V2 = (P_mech - P) / c
    if np.any(V2 < 0.0):
        raise InputError(
            f"no real voltage holds lambda_i = {lambda_i} at P̄ = {P}: the pressure exceeds the purely "
            f"elastic pressure {P_mech} and a voltage can only lower it")
    return np.sqrt(V2)


def complex_step(f, x):
    return np.imag(f(np.asarray(x, dtype=complex) + 1j * _COMPLEX_STEP)) / _COMPLEX_STEP


def stationary_points(df, lo, hi, samples=4000):
    """Roots of df on (lo, hi): scan a geometric grid, then Brent to machine precision."""
    grid = np.geomspace(lo, hi, samples)[1:-1]
    values = df(grid)
    roots = []
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        roots.append(brentq(lambda x: float(df(np.array([x]))[0]), grid[k], grid[k + 1], xtol=1e-14, rtol=1e-15))
    return np.array(roots)


@dataclass(frozen=True)
class LimitPoint:
    """A limit (fold) point of the loading curve: dP̄/dlambda_i = 0 at fixed V̄, or dV̄/dlambda_i = 0 at fixed P̄."""

    lambda_i: float
    P: float
    V: float
    kind: str  # "maximum" or "minimum" of the control parameter along lambda_i

    def to_dict(self) -> dict:
        return {"lambda_i": self.lambda_i, "P": self.P, "V": self.V, "kind": self.kind}


def lambda_window(geometry, material, lambda_range):
    """`stretch_range` a hair inside its ends, for root searches."""
    lo, hi = stretch_range(geometry, material, lambda_range)
    # stay off the locking singularity itself
    return lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo)


def roots_between(f, edges) -> np.ndarray:
    """The roots of f on the intervals between successive `edges`, f monotone on each (so one root at most there),
    to machine precision, sorted and unique (an edge where f vanishes counts)."""
    found = []
    for a, b in zip(edges[:-1], edges[1:]):
        fa, fb = f(a), f(b)
        if fa == 0.0:
            found.append(a)
        elif fa * fb < 0.0:
            found.append(brentq(f, a, b, xtol=1e-14, rtol=1e-15))
    if f(edges[-1]) == 0.0:
        found.append(edges[-1])
    return np.unique(np.array(found))


def pressure_limit_points(V, geometry: Geometry, material: Material, lambda_range=None,
                          n: int = DEFAULT_QUADRATURE) -> list[LimitPoint]:
    """Limit points of P̄(lambda_i) at fixed V̄ (snap-through under pressure control)."""
    lo, hi = lambda_window(geometry, material, lambda_range)
    P_of = lambda lam: (lambda t: t[0] - V**2 * t[1])(pressure_terms(lam, geometry, material, n))
    dP = lambda lam: complex_step(P_of, lam)
    points = []
    for lam in stationary_points(dP, lo, hi):
        curvature = (dP(np.array([lam * (1 + 1e-6)])) - dP(np.array([lam * (1 - 1e-6)])))[0]
        points.append(LimitPoint(float(lam), float(P_of(np.array([lam]))[0]), float(V),
                                 "maximum" if curvature < 0 else "minimum"))
    return points


def voltage_limit_points(P, geometry: Geometry, material: Material, lambda_range=None,
                         n: int = DEFAULT_QUADRATURE) -> list[LimitPoint]:
    """Limit points of V̄(lambda_i) at fixed P̄ (snap-through under voltage control), where V̄ is real."""
    if not geometry.has_de_layer:
        raise InputError("an elastic monolayer (t^d = 1) cannot be loaded by a voltage")
    lo, hi = lambda_window(geometry, material, lambda_range)
    V2_of = lambda lam: (lambda t: (t[0] - P) / t[1])(pressure_terms(lam, geometry, material, n))
    dV2 = lambda lam: complex_step(V2_of, lam)
    points = []
    for lam in stationary_points(dV2, lo, hi):
        V2 = float(V2_of(np.array([lam]))[0])
        if V2 < 0.0:
            continue
        curvature = (dV2(np.array([lam * (1 + 1e-6)])) - dV2(np.array([lam * (1 - 1e-6)])))[0]
        points.append(LimitPoint(float(lam), float(P), math.sqrt(V2), "maximum" if curvature < 0 else "minimum"))
    return points


def snap_through(V, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE) -> tuple[LimitPoint, float]:
    """The snap-through under pressure control at fixed V̄: the first pressure maximum, and the inner stretch of
    the stiffened equilibrium at the same pressure that the balloon jumps to (the largest root there)."""
    points = pressure_limit_points(V, geometry, material, n=n)
    if not points:
        raise InputError(f"no pressure maximum at V̄ = {V}: this balloon inflates without a snap-through")
    return points[0], float(max(equilibria(points[0].P, V, geometry, material, n=n)))


def equilibria(P, V, geometry: Geometry, material: Material, lambda_range=None,
               n: int = DEFAULT_QUADRATURE) -> np.ndarray:
    """Every inner stretch lambda_i in equilibrium under P̄ and V̄ (there can be three), sorted.

    P̄(lambda_i) is monotone between its limit points, so each monotone piece holds at most one root.
    Raises InputError when no state carries these loads.
    """
    if V != 0.0 and not geometry.has_de_layer:
        raise InputError("a voltage needs a DE layer: t^d = 1 is the elastic monolayer")
    lo, hi = lambda_window(geometry, material, lambda_range)
    residual = lambda lam: float(pressure(lam, V, geometry, material, n)) - P
    edges = [lo] + [p.lambda_i for p in pressure_limit_points(V, geometry, material, lambda_range, n)] + [hi]
    roots = roots_between(residual, edges)
    if roots.size == 0:
        P_lo, P_hi = P + residual(lo), P + residual(hi)
        limits = [round(p.P, 6) for p in pressure_limit_points(V, geometry, material, lambda_range, n)]
        raise InputError(
            f"no equilibrium carries P̄ = {P} at V̄ = {V} for lambda_i in ({lo:.4g}, {hi:.4g}): "
            f"P̄ runs from {P_lo:.6g} to {P_hi:.6g} there, with limit points {limits}")
    return roots


def stretch_under_voltage(V, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE,
                          samples: int = 4000) -> float:
    """λ_i^V: the smallest inner stretch in equilibrium under V̄ alone (P̄ = 0), `equilibria(0, V)[0]`.

    P̄(λ_i) runs up from -∞ at the compressive lock, so its first sign change on the grid of `stationary_points`
    brackets the smallest root: one real scan, where `equilibria` first locates every limit point by complex
    steps (a few times the cost)."""
    lo, hi = lambda_window(geometry, material, None)
    grid = np.geomspace(lo, hi, samples)
    residual = pressure(grid, V, geometry, material, n)
    above = np.nonzero(residual >= 0.0)[0]
    if above.size == 0 or above[0] == 0:
        raise InputError(f"no equilibrium carries P̄ = 0 at V̄ = {V} for lambda_i in ({lo:.4g}, {hi:.4g}): P̄ runs "
                         f"from {residual[0]:.6g} to {residual[-1]:.6g} there")
    k = int(above[0])
    return float(roots_between(lambda lam: float(pressure(lam, V, geometry, material, n)), grid[k - 1: k + 1])[0])


# --- the state through the wall ------------------------------------------------------------------------
@dataclass(frozen=True)
class RadialState:
    """A radially symmetric equilibrium: everything follows from lambda_i, V̄ and the scene's parameters.

    P and Q are cached: `radial_stress` needs P at every call (the shooting evaluates it at each step)."""

    lambda_i: float
    V: float
    geometry: Geometry
    material: Material
    quadrature_points: int = DEFAULT_QUADRATURE

    @cached_property
    def P(self) -> float:
        return float(pressure(self.lambda_i, self.V, self.geometry, self.material, self.quadrature_points))

    @property
    def lambda_m(self) -> float:
        return float(interface_stretches(self.lambda_i, self.geometry)[0])

    @property
    def lambda_o(self) -> float:
        return float(interface_stretches(self.lambda_i, self.geometry)[1])

    @cached_property
    def Q(self) -> float:
        """Q = r^2 D_r = R^2 D_R (0 without a DE layer)."""
        if not self.geometry.has_de_layer:
            return 0.0
        return float(self.V * charge_per_voltage(self.lambda_i, self.geometry))

    @property
    def r_i(self) -> float:
        return self.lambda_i * self.geometry.R_i

    @property
    def r_m(self) -> float:
        return self.lambda_m * self.geometry.R_m

    @property
    def r_o(self) -> float:
        return self.lambda_o * self.geometry.R_o

    def current_radius(self, R):
        return np.asarray(R) * hoop_stretch(np.asarray(R), self.lambda_i, self.geometry.R_i)

    def reference_radius(self, r):
        r = np.asarray(r, dtype=float)
        return np.cbrt(r**3 - self.r_i**3 + self.geometry.R_i**3)

    def hoop_stretch(self, R):
        return hoop_stretch(np.asarray(R, dtype=float), self.lambda_i, self.geometry.R_i)

    def nominal_displacement(self, R):
        """D_R(R) = Q/R^2 in the DE layer, 0 in the elastic layer."""
        R = np.asarray(R, dtype=float)
        return np.where(R <= self.geometry.R_m, self.Q / R**2, 0.0)

    def true_field(self, R):
        """E_r = D_r = lambda^-2 D_R (ideal dielectric, epsilon = 1)."""
        return self.nominal_displacement(R) / self.hoop_stretch(R) ** 2

    def _dW_dlambda(self, R):
        lam = self.hoop_stretch(R)
        de = elastic_dW_dlambda(lam, 1.0, self.material.Gd) + electric_dW_dlambda(lam, self.nominal_displacement(R))
        el = elastic_dW_dlambda(lam, self.material.mu_ratio, self.material.Ge)
        return np.where(R <= self.geometry.R_m, de, el)

    def radial_stress(self, R):
        """Cauchy T_rr(R) = -P + int_{R_i}^{R} dW_sph/dlambda / (lambda^2 R) dR (eq. stress)."""
        R = np.atleast_1d(np.asarray(R, dtype=float))
        g, n = self.geometry, self.quadrature_points
        if np.any(R < g.R_i - 1e-14) or np.any(R > g.R_o + 1e-14):
            raise InputError(f"R = {R} is outside the wall [{g.R_i}, {g.R_o}]")
        total = -self.P * np.ones_like(R)
        for a, b in ((g.R_i, g.R_m), (g.R_m, g.R_o)):
            upper = np.clip(R, a, b)
            if b > a:
                X, w = _gauss_nodes(np.full_like(R, a), upper, n)
                mid = 0.5 * (a + b)
                # evaluate on the layer's own side of the interface
                lam = hoop_stretch(X, self.lambda_i, g.R_i)
                if mid <= g.R_m:
                    f = elastic_dW_dlambda(lam, 1.0, self.material.Gd) + electric_dW_dlambda(lam, self.Q / X**2)
                else:
                    f = elastic_dW_dlambda(lam, self.material.mu_ratio, self.material.Ge)
                total = total + np.sum(w * f / (lam**2 * X), axis=-1)
        return total

    def hoop_stress(self, R):
        """T_thetatheta = T_rr + (lambda/2) dW_sph/dlambda (eq. circumferential-stress)."""
        R = np.atleast_1d(np.asarray(R, dtype=float))
        return self.radial_stress(R) + 0.5 * self.hoop_stretch(R) * self._dW_dlambda(R)

    def lagrange_multiplier(self, R):
        """p from T_rr = 2 lambda^-4 W_1 + lambda^-4 D_R^2 - p (DE) or 2 lambda^-4 W_1 - p (elastic)."""
        R = np.atleast_1d(np.asarray(R, dtype=float))
        lam = self.hoop_stretch(R)
        in_de = R <= self.geometry.R_m
        mu = np.where(in_de, 1.0, self.material.mu_ratio)
        W1_twice = np.where(in_de, mu * gent_stiffening(lam, self.material.Gd),
                            mu * gent_stiffening(lam, self.material.Ge))
        return W1_twice * lam**-4 + lam**-4 * self.nominal_displacement(R) ** 2 - self.radial_stress(R)

    def to_dict(self) -> dict:
        return {"lambda_i": float(self.lambda_i), "lambda_m": self.lambda_m, "lambda_o": self.lambda_o,
                "P": self.P, "V": float(self.V)}


def state_at_stretch(lambda_i, V, geometry: Geometry, material: Material,
                     n: int = DEFAULT_QUADRATURE) -> RadialState:
    """The equilibrium with inner stretch lambda_i under the voltage V̄ (its pressure follows)."""
    check_stretch(lambda_i, geometry, material)
    if V != 0.0 and not geometry.has_de_layer:
        raise InputError("a voltage needs a DE layer: t^d = 1 is the elastic monolayer")
    return RadialState(float(lambda_i), float(V), geometry, material, n)


def state_at_loads(lambda_i, P, geometry: Geometry, material: Material, n: int = DEFAULT_QUADRATURE) -> RadialState:
    """The equilibrium with inner stretch lambda_i under the pressure P̄ (its voltage follows)."""
    return state_at_stretch(lambda_i, float(voltage(lambda_i, P, geometry, material, n)), geometry, material, n)


def loading_curve(geometry: Geometry, material: Material, control: str, fixed: float, lambdas,
                  n: int = DEFAULT_QUADRATURE) -> np.ndarray:
    """The control parameter along lambda_i: P̄(lambda_i) at fixed V̄ (control "P") or V̄(lambda_i) at fixed
    P̄ (control "V"; NaN where no real voltage holds the stretch, which callers mask when plotting)."""
    lambdas = np.asarray(lambdas, dtype=float)
    check_stretch(lambdas, geometry, material)
    P_mech, c = pressure_terms(lambdas, geometry, material, n)
    if control == "P":
        return P_mech - fixed**2 * c
    V2 = (P_mech - fixed) / c
    return np.where(V2 >= 0.0, np.sqrt(np.abs(V2)), np.nan)
