"""Beyond the paper: the viscoelastic balloon (docs/viscoelastic.md).  Its limit checks as claims, and the scenes of
the figures `viscous_ramps`, `viscous_creep` and `viscous_rate` (declared here, so that the claims read the answers
the figures stored), with the elastic limits those figures draw.

The paper leaves viscoelasticity out (its conclusion); the claims state what the model must reproduce in its limits:
a ramp much faster than every τ_k follows the elastic solution with the summed moduli μ + Σμ_k (instantaneous), one
much slower the solution with μ alone (relaxed); the dissipation never decreases; zero branch moduli give the
elastic answer; the snap-through voltage rises with the ramp rate between the relaxed and the instantaneous values.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from reproduction.paper.claims.common import Outcome, claim
from reproduction.physics import radial, viscous
from reproduction.scene import Geometry, Loading, Material, Scene
from reproduction.scene.viscous import ViscousSettings

__all__ = ["BREAKDOWN", "BRANCHES", "GEOMETRY", "RAMP_RATES", "SWEEP_RATES", "V_TOP", "breakdown_voltages",
           "creep_scene", "event", "instantaneous_voltage", "ramp_scene", "rate_scenes", "relaxed_voltage",
           "snap_voltages"]

#: The DE monolayer of Fig. 5 (t^d = 0.9, t^e = 1, Gent 97.2) with one Maxwell branch: μ_1/μ^d = 2, τ_1 = 1 s.
GEOMETRY = Geometry(0.9, 1.0)
BRANCHES = ((2.0, 1.0),)
#: Local tolerance and Gauss points of the figures' histories (coarse: the wall quadrature converges at 4 points).
TOL, QUADRATURE = 1e-4, 4
#: The voltage ramps V̄(t) = rate t / τ_1 up to V_TOP, above the instantaneous snap-through voltage.
V_TOP = 1.4
RAMP_RATES = (0.1, 0.01, 0.001)
SWEEP_RATES = (0.001, 0.01, 0.1, 1.0, 10.0)
#: The breakdown field Ē_B0 of `viscous_rate` (k = 0): below the field at the relaxed snap-through (1.16), so the
#: balloon breaks down before it snaps at every rate.
BREAKDOWN = 0.8


def _model(branches=BRANCHES) -> viscous.Viscoelastic:
    return viscous.Viscoelastic(de=branches)


def ramp_scene(rate: float, breakdown: float | None = None, top: float = V_TOP, branches=BRANCHES, tol: float = TOL,
               name: str = "") -> Scene:
    """The DE monolayer under the voltage ramp V̄ = rate t/τ_1 from 0 to `top` at P̄ = 0 (the history ask)."""
    tau = branches[0][1]
    material = Material(viscous=ViscousSettings(branches=branches, tol=tol, quadrature=QUADRATURE))
    end = float(f"{top / rate * tau:.12g}")  # 14.0, not 13.999999999999998: the scene files write it so
    loading = Loading(control="V", P=0.0, breakdown=breakdown, history=((0.0, 0.0), (end, top)))
    return Scene(GEOMETRY, material, loading, asks=("history",),
                 name=name or f"viscous ramp dV/dt = {rate:g} per tau" + ("" if breakdown is None else
                                                                          f", E_B0 = {breakdown:g}"))


def rate_scenes() -> list[Scene]:
    """The scenes of `viscous_rate`: every rate of SWEEP_RATES without breakdown (the snap-through), then with
    Ē_B0 = BREAKDOWN."""
    return [ramp_scene(r) for r in SWEEP_RATES] + [ramp_scene(r, BREAKDOWN) for r in SWEEP_RATES]


def creep_scene() -> Scene:
    """The scene of `viscous_creep` (examples/viscous_creep.toml): the bilayer t^d = 0.9, t^e = 0.95, G = 50, a
    branch in each layer, P̄ raised to 0.35 in 0.01 s and held to 60 s, modes 2-4 watched."""
    material = Material(mu_ratio=1.0, Gd=50.0, Ge=50.0, viscous=ViscousSettings(
        branches=((2.0, 1.0),), coating_branches=((1.0, 5.0),), tol=1e-6, quadrature=12, modes=(2, 3, 4)))
    loading = Loading(control="P", V=0.0, history=((0.0, 0.0), (0.01, 0.35), (60.0, 0.35)))
    return Scene(Geometry(0.9, 0.95), material, loading, asks=("history",), name="viscous creep")


def event(answer: dict, kind: str | None = None) -> dict | None:
    """The first event of the history answer (of `kind`, if given), None if none."""
    return next((e for e in answer["events"] if kind is None or e["kind"] == kind), None)


# --- the elastic limits ------------------------------------------------------------------------------------------
def relaxed_voltage(lambda_i, branches=BRANCHES):
    """V̄(λ_i) at P̄ = 0 of the equilibrium springs alone (μ: the relaxed limit, eq. V-pressure at ξ = λ)."""
    return radial.voltage(np.asarray(lambda_i, float), 0.0, GEOMETRY, Material())


def instantaneous_voltage(lambda_i, branches=BRANCHES):
    """V̄(λ_i) at P̄ = 0 with the summed moduli μ + Σμ_k (the instantaneous limit, ξ = 1), in units of μ^d:
    √(Σ) times the voltage of the summed material in its own units."""
    model = _model(branches)
    return math.sqrt(model.scale) * radial.voltage(np.asarray(lambda_i, float), 0.0, GEOMETRY,
                                                   model.summed(Material()))


def snap_voltages(branches=BRANCHES) -> dict:
    """{relaxed, instantaneous: (λ_i, V̄)} at the voltage maximum of each elastic limit."""
    out = {}
    for key, material, scale in (("relaxed", Material(), 1.0),
                                 ("instantaneous", _model(branches).summed(Material()), _model(branches).scale)):
        top = next(p for p in radial.voltage_limit_points(0.0, GEOMETRY, material) if p.kind == "maximum")
        out[key] = (top.lambda_i, math.sqrt(scale) * top.V)
    return out


def _field(voltage, lambda_i):
    """Ē at the inner electrode under V̄ at λ_i: Q̄/r_i² with Q̄ = V̄ q(λ_i)."""
    return voltage * radial.charge_per_voltage(lambda_i, GEOMETRY) / (lambda_i * GEOMETRY.R_i) ** 2


def breakdown_voltages(E_B0: float = BREAKDOWN, branches=BRANCHES) -> dict:
    """{relaxed, instantaneous: (λ_i, V̄)} where the field of each elastic limit first reaches Ē_B0 (k = 0) on its
    loading branch (before its voltage maximum); None where it does not."""
    out = {}
    for key, curve in (("relaxed", relaxed_voltage), ("instantaneous", instantaneous_voltage)):
        top = snap_voltages(branches)[key][0]
        f = lambda lam: float(_field(curve(lam, branches), lam)) - E_B0
        lam = brentq(f, 1.0 + 1e-9, top, xtol=1e-13) if f(top) > 0.0 else None
        out[key] = None if lam is None else (lam, float(curve(lam, branches)))
    return out


# --- the claims --------------------------------------------------------------------------------------------------
FIGURE = "beyond the paper: viscoelasticity"
LIMITS = "its own ramp, 1e8 times faster or slower than τ_1 (no figure draws these limits to 1e-6)"


def _limit_error(ctx, rate: float, top: float, curve) -> tuple[float, int]:
    """The largest |λ_i(t) - λ_i^elastic(V̄(t))| over the steps of a ramp at `rate` per τ_1 to `top` (tol 1e-8),
    λ_i^elastic the smallest root of `curve`(λ_i) = V̄ on the loading branch; and the number of states compared."""
    answer = ctx.answers(ramp_scene(rate, top=top, tol=1e-8))["history"]
    lam, V = np.array(answer["series"]["lambda_i"]), np.array(answer["series"]["V"])
    errors = [abs(x - brentq(lambda y: float(curve(y)) - v, 1.0, 1.3, xtol=1e-14)) for x, v in zip(lam[1:], V[1:])]
    return max(errors), len(errors)


@claim("viscous-fast-ramp", FIGURE, "a voltage ramp much faster than every τ_k follows the instantaneous elastic "
       "solution (μ + Σμ_k)", "λ_i of the elastic solution with μ + Σμ_k", "1e-6 in λ_i at every step; V̄ ramped "
       "to 0.9 (above the relaxed snap-through voltage) in 1e-8 τ_1", computes=LIMITS,
       scenes=lambda mesh: [ramp_scene(0.9e8, top=0.9, tol=1e-8)])
def _fast(ctx):
    error, n = _limit_error(ctx, 0.9e8, 0.9, instantaneous_voltage)
    return Outcome(f"max |Δλ_i| = {error:.1e} over {n} steps", error < 1e-6,
                   "the branches have no time to relax: ξ = 1 and the balance is the elastic one with the summed "
                   "moduli, solved independently by `radial.voltage`")


@claim("viscous-slow-ramp", FIGURE, "a voltage ramp much slower than every τ_k follows the relaxed elastic solution "
       "(μ alone)", "λ_i of the elastic solution with μ", "1e-6 in λ_i at every step; V̄ ramped to 0.5 in 1e8 τ_1",
       computes=LIMITS, scenes=lambda mesh: [ramp_scene(0.5e-8, top=0.5, tol=1e-8)])
def _slow(ctx):
    error, n = _limit_error(ctx, 0.5e-8, 0.5, relaxed_voltage)
    return Outcome(f"max |Δλ_i| = {error:.1e} over {n} steps", error < 1e-6,
                   "the branches relax as the load rises: ξ = λ and they carry nothing")


@claim("viscous-dissipation", FIGURE, "the dissipated energy is never negative and never decreases along a history",
       "D(t) >= 0, non-decreasing", "exact (no negative increment), over the three ramps of viscous_ramps")
def _dissipation(ctx):
    rows, holds = [], True
    for rate in RAMP_RATES:
        D = np.array(ctx.answers(ramp_scene(rate))["history"]["series"]["dissipated"])
        ok = D.min() >= 0.0 and np.all(np.diff(D) >= 0.0)
        holds &= bool(ok) and D[-1] > 0.0
        rows.append(f"rate {rate:g}: D(end) = {D[-1]:.3e}, min increment {np.diff(D).min():.1e}")
    return Outcome("; ".join(rows), holds)


@claim("viscous-zero-branches", FIGURE, "with zero branch moduli the history reproduces the elastic answer",
       "λ_i of the elastic solution with μ", "1e-10 in λ_i at every step; V̄ ramped to 0.6 at 0.01 per τ",
       computes="a ramp of a material with μ_1 = 0 (no figure draws one)",
       scenes=lambda mesh: [ramp_scene(0.01, top=0.6, branches=((0.0, 1.0),))])
def _zero(ctx):
    answer = ctx.answers(ramp_scene(0.01, top=0.6, branches=((0.0, 1.0),)))["history"]
    lam, V = np.array(answer["series"]["lambda_i"]), np.array(answer["series"]["V"])
    errors = [abs(x - brentq(lambda y: float(relaxed_voltage(y)) - v, 1.0, 1.3, xtol=1e-14))
              for x, v in zip(lam[1:], V[1:])]
    D = max(answer["series"]["dissipated"])
    return Outcome(f"max |Δλ_i| = {max(errors):.1e} over {len(errors)} steps, dissipated {D:g}",
                   max(errors) < 1e-10 and D == 0.0)


@claim("viscous-snap-rate", FIGURE, "the snap-through voltage rises with the ramp rate, between the relaxed and the "
       "instantaneous snap-through voltages", "V̄_relaxed < V̄_snap(rate) increasing < V̄_instantaneous",
       "strict, over the rates of viscous_rate (0.001 ... 10 per τ_1)")
def _snap_rate(ctx):
    limits = snap_voltages()
    lo, hi = limits["relaxed"][1], limits["instantaneous"][1]
    snaps = [event(ctx.answers(s)["history"], "snap-through") for s in rate_scenes()[:len(SWEEP_RATES)]]
    V = [e["V"] if e else float("nan") for e in snaps]
    holds = all(lo < v < hi for v in V) and all(b > a for a, b in zip(V, V[1:]))
    return Outcome(", ".join(f"{r:g}: {v:.4f}" for r, v in zip(SWEEP_RATES, V)) + f" (limits {lo:.4f}, {hi:.4f})",
                   holds, "a slow ramp creeps past the relaxed maximum before the instantaneous fold is met, so the "
                          "slowest rate still snaps above the relaxed voltage")
