"""Viscoelastic layers for the radial problem (docs/viscoelastic.md).

Each layer is its equilibrium Gent spring (μ, G) in parallel with Maxwell branches k: a Gent spring (μ_k, the same
G) in series with a linear dashpot, τ_k = η_k/μ_k in seconds.  F = F_e,k F_v,k with F_v,k = diag(ξ^-2, ξ, ξ) in
(r, θ, φ), so the branch spring sees the hoop stretch λ_e = λ/ξ (eq. V-kinematics).  The state is s = ln ξ at the
Gauss-Legendre nodes of each layer (the nodes of `radial.pressure_terms`), shape (K, N): K branch slots (the DE
layer's branches, then the coating's), N nodes (the DE layer's n, then the coating's n).

The evolution law, the dashpot's rate of deformation equal to the deviatoric Cauchy stress of its spring over 2η_k:

    ds/dt = (λ_e^2 - λ_e^-4) f_G(λ_e) / (6 τ_k)                               (eq. V-evolution)

and the pressure of the state (the radial balance integrated through the wall, eq. V-pressure):

    P̄ = P_mech(λ_i) - X^2 c_X(λ_i) + Σ_k ∫ λ_e dW_k/dλ_e (λ_e) / (λ^3 R) dR.

Moduli are ratios to the layer's equilibrium modulus (μ^d = 1; the coating's branches scale with μ^e/μ^d).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from reproduction.errors import InputError
from reproduction.physics import radial
from reproduction.scene import Geometry, Material

__all__ = ["MaxwellBranch", "Viscoelastic", "WallGrid", "wall_grid", "maxwell_branches", "branch_stretch",
           "viscous_pressure", "state_pressure", "loads_residual", "evolution_rate", "rate_slope",
           "dissipation_density", "dissipation_rate", "spring_sums", "node_values"]


@dataclass(frozen=True)
class MaxwellBranch:
    """One Maxwell branch: modulus `mu` (ratio to its layer's equilibrium modulus, >= 0) and relaxation time `tau`
    (seconds, > 0)."""

    mu: float
    tau: float

    def __post_init__(self) -> None:
        for name, label in (("mu", "branch modulus mu_k"), ("tau", "relaxation time tau_k")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise InputError(f"{label} = {value!r} must be a number")
            if not math.isfinite(float(value)):
                raise InputError(f"{label} = {value} must be finite")
            object.__setattr__(self, name, float(value))
        if self.mu < 0.0:
            raise InputError(f"branch modulus mu_k = {self.mu} must be >= 0 (a spring cannot store negative energy)")
        if self.tau <= 0.0:
            raise InputError(f"relaxation time tau_k = {self.tau} s must be positive")


def maxwell_branches(items) -> tuple[MaxwellBranch, ...]:
    """Branches from (mu, tau) pairs, {"mu", "tau"} mappings or `MaxwellBranch`es."""
    out = []
    for item in items or ():
        if isinstance(item, MaxwellBranch):
            out.append(item)
        elif isinstance(item, dict):
            extra = set(item) - {"mu", "tau"}
            if extra or {"mu", "tau"} - set(item):
                raise InputError(f"a branch is {{mu = ..., tau = ...}}, got keys {sorted(item)}")
            out.append(MaxwellBranch(item["mu"], item["tau"]))
        else:
            mu, tau = item
            out.append(MaxwellBranch(mu, tau))
    return tuple(out)


@dataclass(frozen=True)
class Viscoelastic:
    """The Maxwell branches of the DE layer (`de`) and of the elastic coating (`coating`)."""

    de: tuple = ()
    coating: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "de", maxwell_branches(self.de))
        object.__setattr__(self, "coating", maxwell_branches(self.coating))

    @property
    def taus(self) -> np.ndarray:
        return np.array([b.tau for b in self.de + self.coating])

    def summed(self, material: Material) -> Material:
        """The instantaneous elastic material: moduli μ + Σμ_k per layer, in units of the DE layer's sum (the
        glassy limit; `scale` is that sum)."""
        return Material(material.mu_ratio * self.coating_sum / self.scale, material.Gd, material.Ge, material.model)

    @property
    def scale(self) -> float:
        return 1.0 + sum(b.mu for b in self.de)

    @property
    def coating_sum(self) -> float:
        return 1.0 + sum(b.mu for b in self.coating)


@dataclass(frozen=True)
class WallGrid:
    """The wall's nodes and the branch slots on them: R, w (N,) (Gauss-Legendre per layer, n each), G (N,) the
    Gent parameter at each node, mu (K, N) the slot's modulus at each node (0 outside its layer), tau (K,)."""

    geometry: Geometry
    material: Material
    n: int
    R: np.ndarray
    w: np.ndarray
    G: np.ndarray
    mu: np.ndarray
    tau: np.ndarray
    in_de: np.ndarray

    @cached_property
    def active(self) -> np.ndarray:
        return self.mu > 0.0

    @cached_property
    def inv_G(self) -> np.ndarray:
        """1/G at each node (0 for a neo-Hookean layer)."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.G

    @cached_property
    def inv_tau(self) -> np.ndarray:
        return 1.0 / (6.0 * self.tau[:, None])

    @property
    def shape(self) -> tuple[int, int]:
        return self.mu.shape


def wall_grid(geometry: Geometry, material: Material, viscous: Viscoelastic, n: int = 16) -> WallGrid:
    """The nodes and branch slots of a wall (n Gauss-Legendre points per layer)."""
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise InputError(f"wall quadrature n = {n!r} must be an integer >= 2")
    x, w = radial.legendre_rule(int(n))
    R, W, G, de = [], [], [], []
    for a, b, gent, is_de, present in ((geometry.R_i, geometry.R_m, material.Gd, True, geometry.has_de_layer),
                                       (geometry.R_m, geometry.R_o, material.Ge, False, geometry.has_elastic_layer)):
        if present:
            half = 0.5 * (b - a)
            R.append(a + half * (x + 1.0))
            W.append(half * w)
            G.append(np.full(n, gent))
            de.append(np.full(n, is_de))
    R, W, G, de = (np.concatenate(v) for v in (R, W, G, de))
    slots = [(b.mu * de, b.tau) for b in viscous.de] + [(b.mu * material.mu_ratio * ~de, b.tau)
                                                       for b in viscous.coating]
    mu = np.array([m for m, _ in slots]).reshape(len(slots), R.size)
    tau = np.array([t for _, t in slots], dtype=float)
    return WallGrid(geometry, material, int(n), R, W, G, mu, tau, de)


def node_values(lambda_i, grid: WallGrid):
    """Hoop stretch λ(R) at the nodes (eq. deformation_equation); lambda_i scalar (real or complex) -> (N,)."""
    return radial.hoop_stretch(grid.R, lambda_i, grid.geometry.R_i)


def branch_stretch(lam, s):
    """λ_e = λ/ξ = λ e^-s, the hoop stretch of a branch spring (eq. V-kinematics)."""
    return lam * np.exp(-s)


def _gent(lam_e, inv_G):
    """Gent factor 1/(1 - (I_1 - 3)/G) at λ_e, from 1/G."""
    return 1.0 / (1.0 - (2.0 * lam_e**2 + lam_e**-4 - 3.0) * inv_G)


def viscous_pressure(lambda_i, s, grid: WallGrid):
    """Σ_k ∫ λ_e dW_k/dλ_e / (λ^3 R) dR, the branches' share of P̄ (eq. V-pressure); s (K, N)."""
    if grid.mu.size == 0:
        return 0.0 * lambda_i
    lam = node_values(lambda_i, grid)
    lam_e = branch_stretch(lam, s)
    dW = 2.0 * grid.mu * (lam_e - lam_e**-5) * _gent(lam_e, grid.inv_G)
    return np.sum(grid.w * lam_e * dW / (lam**3 * grid.R))


def state_pressure(lambda_i, X, s, grid: WallGrid, electrical: str = "V"):
    """P̄ of the state (eq. V-pressure): X the voltage V̄ (electrical "V") or the charge Q̄ ("Q"); lambda_i scalar,
    real or complex (complex-step derivatives)."""
    terms = radial.pressure_terms if electrical == "V" else radial.charge_terms
    P_mech, c = terms(np.asarray([lambda_i]), grid.geometry, grid.material, grid.n)
    return P_mech[0] - X**2 * c[0] + viscous_pressure(lambda_i, s, grid)


def loads_residual(lambda_i, s, mechanical: str, m_value: float, X: float, grid: WallGrid, electrical: str = "V",
                   reservoir: float = 0.0):
    """The mechanical condition of the cavity: P̄ - P̄_held (mechanical "P"), P̄ (v̄_cav + v̄_res) - n̄ ("gas") or
    v̄_cav - v̄ ("volume"), at the electrical load X."""
    if mechanical == "volume":
        return radial.cavity_volume(lambda_i, grid.geometry) - m_value
    P = state_pressure(lambda_i, X, s, grid, electrical)
    if mechanical == "gas":
        return P * (radial.cavity_volume(lambda_i, grid.geometry) + reservoir) - m_value
    return P - m_value


def evolution_rate(lam, s, grid: WallGrid):
    """ds/dt = (λ_e^2 - λ_e^-4) f_G(λ_e) / (6 τ_k) (eq. V-evolution), (K, N); 0 on a slot's inactive nodes."""
    lam_e = branch_stretch(lam, s)
    rate = (lam_e**2 - lam_e**-4) * _gent(lam_e, grid.inv_G) * grid.inv_tau
    return np.where(grid.active, rate, 0.0)


def rate_slope(lam, s, grid: WallGrid):
    """∂(ds/dt)/∂λ_e (K, N): the evolution's sensitivity (∂/∂s = -λ_e ∂/∂λ_e, ∂/∂λ = e^-s ∂/∂λ_e)."""
    lam_e = branch_stretch(lam, s)
    f = _gent(lam_e, grid.inv_G)
    slope = ((2.0 * lam_e + 4.0 * lam_e**-5) * f
             + (lam_e**2 - lam_e**-4) * f**2 * (4.0 * lam_e - 4.0 * lam_e**-5) * grid.inv_G) * grid.inv_tau
    return np.where(grid.active, slope, 0.0)


def dissipation_density(lam, s, grid: WallGrid):
    """Dissipation rate per unit volume, Σ_k 2η_k D_v:D_v = Σ_k 12 μ_k τ_k (ds/dt)^2 >= 0 (eq. V-dissipation), (N,)."""
    rate = evolution_rate(lam, s, grid)
    return np.sum(12.0 * grid.mu * grid.tau[:, None] * rate**2, axis=0)


def dissipation_rate(lambda_i, s, grid: WallGrid) -> float:
    """The wall's dissipation rate in units of (4π/3) μ^d R_o^3 per second: 3 ∫ R^2 (density) dR."""
    lam = node_values(lambda_i, grid)
    return float(3.0 * np.sum(grid.w * grid.R**2 * dissipation_density(lam, s, grid)))


def spring_sums(lam, s_nodes, mu, G, tau_mask=None):
    """Sums over the springs in parallel at one set of points (the viscous state frozen; eqs. V-tangent):
    (Σ f1 b_r, Σ f1 b_t, Σ f2 (b_r - b_t) b_r, Σ f2 (b_r - b_t) b_t, Σ f2 (b_r - b_t)^2) for the branch springs
    only, f1 = 2W_1, f2 = 4W_11 of a Gent spring at λ_e = λ e^-s, b_r = λ_e^-4, b_t = λ_e^2.

    lam (...,), s_nodes (K, ...), mu (K,) or (K, ...), G broadcast with lam."""
    s_nodes = np.asarray(s_nodes, dtype=float)
    lam_e = branch_stretch(np.asarray(lam, dtype=float)[None], s_nodes)
    mu = np.asarray(mu, dtype=float)
    mu = mu.reshape(mu.shape + (1,) * (s_nodes.ndim - mu.ndim))
    with np.errstate(divide="ignore"):
        inv = 1.0 / np.asarray(G, dtype=float)
    den = 1.0 - (2.0 * lam_e**2 + lam_e**-4 - 3.0) * inv
    f1, f2 = mu / den, 2.0 * mu * inv / den**2
    b_r, b_t = lam_e**-4, lam_e**2
    diff = b_r - b_t
    return tuple(np.sum(v, axis=0) for v in (f1 * b_r, f1 * b_t, f2 * diff * b_r, f2 * diff * b_t, f2 * diff**2))
