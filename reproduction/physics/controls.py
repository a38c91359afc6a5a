"""Charge, gas and volume control of the radially symmetric balloon (docs/incremental.md §10).

The paper holds the cavity by its pressure P̄ and the electrodes by the voltage V̄.  A balloon can also be held by
a charge source (Q̄ fixed), by a fixed amount of ideal gas at fixed temperature in the cavity and an optional
reservoir (P̄ (v̄_cav + v̄_res) = n̄), or by a prescribed cavity volume (`scene.Loading` has the units).  The
equilibrium states do not depend on the control: with q = Q̄/V̄ (`radial.charge_per_voltage`),

    P̄ = P_mech(λ_i) - V̄^2 c(λ_i) = P_mech(λ_i) - Q̄^2 c(λ_i)/q(λ_i)^2,   n̄ = P̄ (v̄_cav + v̄_res),   v̄_cav = (λ_i R_i)^3,

so a state is fixed by λ_i and one load of each kind.  A loading path steps one load and holds one of the
other kind (`Loading.mechanical`, `Loading.electrical`); `states` gives every load along the family of states
it sweeps, `stepped_load` the stepped one as a smooth function of λ_i (V̄^2 or Q̄^2 for the electrical loads),
and its limit points are where the held pair of loads loses the stability of the radially symmetric
increment m = 0 (the snap-through under that control).

What a control changes in the incremental problem (Section 3): nothing for m >= 1 (a uniform pressure, charge
or potential increment is orthogonal to P_m, so the follower pressure and Φ = 0 on both electrodes hold as under
P̄ and V̄); for m = 0 the inner face and the inner electrode get the control's conditions.  `m0_determinant`
solves that m = 0 problem from the Stroh rows (`stroh.stroh_matrix` at M = 0) and vanishes at the limit points
of the stepped load: the independent check of the derivation (tests/test_controls.py).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from reproduction.errors import InputError
from reproduction.physics import radial, stability, stroh
from reproduction.scene import ELECTRICAL_CONTROLS, MECHANICAL_CONTROLS, Geometry, Loading, Material

#: The paper's loadings: stepped P̄ at fixed V̄, stepped V̄ at fixed P̄ (`stability.loading_path` builds them).
PAPER_CONTROLS = (("P", "P", "V"), ("V", "P", "V"))


def is_paper_control(loading: Loading) -> bool:
    return (loading.control, loading.mechanical, loading.electrical) in PAPER_CONTROLS


def electric_terms(lambda_i, electrical: str, geometry: Geometry, material: Material, n: int):
    """(P_mech, c_X) with P̄ = P_mech - X^2 c_X, X = V̄ (electrical "V") or Q̄ ("Q")."""
    terms = radial.pressure_terms if electrical == "V" else radial.charge_terms
    return terms(lambda_i, geometry, material, n)


def _electrical_square(lambda_i, loading: Loading, geometry: Geometry, material: Material, n: int):
    """(X^2, P̄) along the path: X = V̄ or Q̄ is held under a mechanical control (P̄ = P_mech - X^2 c_X); under an
    electrical one P̄ is the held cavity load (P̄, or the gas pressure n̄/(v̄_cav + v̄_res)) and X follows."""
    lam = np.asarray(lambda_i)
    P_mech, c = electric_terms(lam, loading.electrical, geometry, material, n)
    if loading.control in MECHANICAL_CONTROLS:
        X2 = np.full(lam.shape, loading.fixed**2)
        return X2, P_mech - X2 * c
    held = loading.fixed if loading.mechanical == "P" else loading.fixed / (radial.cavity_volume(lam, geometry)
                                                                           + loading.reservoir)
    X2 = (P_mech - held) / c
    # the path starts where the stepped V̄ or Q̄ is 0: rounding may leave its square a hair below zero there
    X2 = np.where((np.real(X2) < 0.0) & (np.real(X2) > -1e-12 * np.maximum(1.0, np.abs(P_mech / c))), 0.0, X2)
    return X2, held * np.ones_like(X2)


def stepped_load(lambda_i, loading: Loading, geometry: Geometry, material: Material,
                 n: int = radial.DEFAULT_QUADRATURE):
    """The load the path steps, along λ_i (complex λ_i for complex-step derivatives): P̄, n̄ or v̄_cav, or V̄^2,
    Q̄^2 for the electrical controls (smooth where the load passes 0, negative where no real one holds λ_i)."""
    X2, P = _electrical_square(lambda_i, loading, geometry, material, n)
    if loading.control in ELECTRICAL_CONTROLS:
        return X2
    v = radial.cavity_volume(lambda_i, geometry)
    if loading.control == "volume":
        return v * np.ones_like(X2)
    return P if loading.control == "P" else P * (v + loading.reservoir)


def states(lambda_i, loading: Loading, geometry: Geometry, material: Material,
           n: int = radial.DEFAULT_QUADRATURE) -> dict:
    """Every load of the states the loading's path sweeps, at the inner stretches lambda_i (arrays): P̄, V̄, Q̄, the
    true field at the inner electrode Ē = Q̄/r_i^2 (eqs. max1sphere, connection with ε = 1), the cavity volume
    v̄_cav and the gas amount n̄ = P̄ (v̄_cav + v̄_res); all NaN where no real V̄ or Q̄ holds λ_i."""
    lam = np.asarray(lambda_i, float)
    X2, P = _electrical_square(lam, loading, geometry, material, n)
    X = np.sqrt(np.where(X2 >= 0.0, X2, np.nan))
    P = np.where(np.isnan(X), np.nan, P)
    if geometry.has_de_layer:
        q = radial.charge_per_voltage(lam, geometry)
        V, Q = (X, X * q) if loading.electrical == "V" else (X / q, X)
    else:
        V = Q = np.zeros_like(lam)
    v = radial.cavity_volume(lam, geometry)
    return {"lambda_i": lam, "P": P, "V": V, "Q": Q, "E": Q / (lam * geometry.R_i) ** 2, "volume": v,
            "gas": P * (v + loading.reservoir)}


def state_keys(loading: Loading) -> tuple[str, ...]:
    """The loads an answer reports: P̄, V̄, Q̄, Ē, and the cavity volume and the gas amount under the controls that
    hold them."""
    return ("lambda_i", "P", "V", "Q", "E") + {"P": (), "gas": ("volume", "gas"), "volume": ("volume",)}[
        loading.mechanical]


def state_dict(values: dict, k: int, loading: Loading) -> dict:
    """One state of `states` as plain numbers (`state_keys`)."""
    return {key: float(np.asarray(values[key]).reshape(-1)[k]) for key in state_keys(loading)}


def state_at(lambda_i: float, loading: Loading, geometry: Geometry, material: Material,
             n: int = radial.DEFAULT_QUADRATURE) -> dict:
    """The state at one inner stretch on the loading's path (InputError where no real load holds it)."""
    radial.check_stretch(lambda_i, geometry, material)
    values = states(np.array([float(lambda_i)]), loading, geometry, material, n)
    if np.isnan(values["V"][0]):
        raise InputError(f"no real {loading.electrical} holds lambda_i = {lambda_i} under the held "
                         f"{loading.mechanical} = {loading.fixed}: the held load exceeds what the wall carries there")
    out = state_dict(values, 0, loading)
    lambda_m, lambda_o = radial.interface_stretches(float(lambda_i), geometry)
    return {**out, "lambda_m": float(lambda_m), "lambda_o": float(lambda_o)}


# --- equilibria and limit points ----------------------------------------------------------------------------
def _slope(loading, geometry, material, n):
    return lambda lam: radial.complex_step(lambda x: stepped_load(x, loading, geometry, material, n), lam)


def limit_stretches(loading: Loading, geometry: Geometry, material: Material, lo: float, hi: float,
                    n: int = radial.DEFAULT_QUADRATURE) -> np.ndarray:
    """Every λ_i in (lo, hi) where the stepped load is stationary (including where V̄^2 < 0), sorted."""
    return np.array(_limit_stretches(loading, geometry, material, float(lo), float(hi), n))


@lru_cache(maxsize=1024)
def _limit_stretches(loading, geometry, material, lo, hi, n) -> tuple:
    """Kept: the limit points and the snap target of a scene scan the same stepped load (the arguments are frozen)."""
    if loading.control == "volume":
        return ()  # v̄_cav = (λ_i R_i)^3 is monotone
    return tuple(radial.stationary_points(_slope(loading, geometry, material, n), lo, hi).tolist())


def roots(f, loading: Loading, geometry: Geometry, material: Material, lo: float, hi: float,
          n: int = radial.DEFAULT_QUADRATURE) -> np.ndarray:
    """The roots of f(λ_i) = stepped load - a constant on (lo, hi): f is monotone between the limit points."""
    return radial.roots_between(f, [lo] + list(limit_stretches(loading, geometry, material, lo, hi, n)) + [hi])


def stepped_value(loading: Loading) -> float:
    """The value of the stepped load at the scene's loads (squared for V̄, Q̄, as `stepped_load`)."""
    value = {"P": loading.P, "V": loading.V**2, "Q": loading.charge**2, "gas": loading.gas_amount,
             "volume": loading.volume}[loading.control]
    if value is None:
        raise InputError(f"control {loading.control} needs the load it is held at ("
                         f"{'gas_amount' if loading.control == 'gas' else 'volume'}), or lambda_i")
    return float(value)


def equilibria_under(loading: Loading, geometry: Geometry, material: Material, lambda_range=None,
               n: int = radial.DEFAULT_QUADRATURE) -> np.ndarray:
    """Every λ_i in equilibrium under the loading's loads (the stepped load at its scene value, the other held),
    sorted (there can be three); InputError if none.  Under P̄ and V̄ these are `radial.equilibria`'s."""
    lo, hi = radial.lambda_window(geometry, material, lambda_range)
    target = stepped_value(loading)
    f = lambda lam: float(stepped_load(np.array([lam]), loading, geometry, material, n)[0]) - target
    found = roots(f, loading, geometry, material, lo, hi, n)
    # V̄ and Q̄ are real where their square is >= 0, so the roots at a target >= 0 are all states
    if found.size == 0:
        raise InputError(f"no equilibrium carries the loads of control {loading.control} (stepped value "
                         f"{target:g}, held {loading.fixed:g}) for lambda_i in ({lo:.4g}, {hi:.4g}): the stepped "
                         f"load runs from {f(lo) + target:.6g} to {f(hi) + target:.6g} there")
    return found


def limit_points(loading: Loading, geometry: Geometry, material: Material, lambda_range=None,
                 n: int = radial.DEFAULT_QUADRATURE) -> list[dict]:
    """The limit points of the stepped load along λ_i where a real load holds the state: each a state
    (`state_dict`) with `kind` "maximum" or "minimum".  Under P̄ and V̄ these are `radial.pressure_limit_points`
    and `radial.voltage_limit_points`; under the held pair they are where m = 0 loses stability."""
    lo, hi = radial.lambda_window(geometry, material, lambda_range)
    found = limit_stretches(loading, geometry, material, lo, hi, n)
    if found.size == 0:
        return []
    values = states(found, loading, geometry, material, n)
    slope = _slope(loading, geometry, material, n)
    out = []
    for k, lam in enumerate(found):
        if np.isnan(values["V"][k]) or (loading.control == "gas" and not values["gas"][k] > 0.0):
            continue  # no real load, or no gas, holds this state
        curvature = (slope(np.array([lam * (1 + 1e-6)])) - slope(np.array([lam * (1 - 1e-6)])))[0]
        out.append({**state_dict(values, k, loading), "kind": "maximum" if curvature < 0 else "minimum"})
    return out


def snap_target(lambda_s: float, loading: Loading, geometry: Geometry, material: Material, direction: float = 1.0,
                n: int = radial.DEFAULT_QUADRATURE) -> float | None:
    """The target of a snap-through from the limit point λ_s: the first equilibrium at the same loads beyond the
    next limit point in `direction` (+1: inflating), within the material's window (None if the stepped load
    never regains its value at λ_s there)."""
    lo, hi = radial.lambda_window(geometry, material, loading.lambda_range)
    level = float(stepped_load(np.array([lambda_s]), loading, geometry, material, n)[0])
    f = lambda lam: float(stepped_load(np.array([lam]), loading, geometry, material, n)[0]) - level
    # past the next limit point: the double root at λ_s itself is not a target
    after = [lam for lam in limit_stretches(loading, geometry, material, lo, hi, n)
             if (lam - lambda_s) * direction > 1e-9 * lambda_s]
    if not after:
        return None
    start = min(after, key=lambda lam: abs(lam - lambda_s))
    a, b = (start, hi) if direction > 0 else (lo, start)
    found = roots(f, loading, geometry, material, a, b, n)
    if found.size == 0:
        return None
    return float(found[0] if direction > 0 else found[-1])


# --- loading paths ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ControlledPath(stability.LoadingPath):
    """A loading path of any control: `stability.LoadingPath` whose loads follow `loading` (`states`), so that
    the impedance method (m >= 1, unchanged by the control) runs along it."""

    loading: Loading = Loading()

    def loads(self, lambda_i):
        values = states(np.asarray(lambda_i, float), self.loading, self.geometry, self.material, self.quadrature)
        if np.any(np.isnan(values["V"])):
            raise InputError(f"no real load holds lambda_i = {lambda_i} on this {self.control}-controlled path")
        return values["P"], values["V"]


def path_under(loading: Loading, geometry: Geometry, material: Material, side: str, lambda_range=None,
                 n: int = radial.DEFAULT_QUADRATURE) -> stability.LoadingPath:
    """The path of `loading` on `side`, from the state where the stepped load is zero (the natural state, or the
    state the held load makes) to the end of the window, or to where the stepped load would change sign (an
    electrical load or a gas amount cannot): `stability.loading_path` for the paper's controls."""
    if is_paper_control(loading):
        return stability.loading_path(geometry, material, loading.control, loading.fixed, side, lambda_range, n)
    if side not in loading.sides:
        raise InputError(f"a {loading.control}-controlled path runs on the side(s) {', '.join(loading.sides)}, "
                         f"not {side}")
    lo, hi = stability.path_window(geometry, material, lambda_range)
    margin = stability.END_MARGIN
    if loading.control in ELECTRICAL_CONTROLS:
        held = loading
    else:
        # the start is the pressure-free state under the held electrical load
        held = dataclasses.replace(loading, control="P", P=0.0, gas_amount=None, reservoir=0.0, volume=None)
    f = lambda lam: float(stepped_load(np.array([lam]), held, geometry, material, n)[0])
    zeros = roots(f, held, geometry, material, lo, hi, n)
    if loading.fixed == 0.0 and (loading.control in MECHANICAL_CONTROLS or loading.mechanical == "P"):
        zeros = np.array([1.0] + [z for z in zeros if z > 1.0 + 1e-9])  # the natural state, exactly
    if zeros.size == 0:
        raise InputError(f"no state of the {loading.control}-controlled path has a zero stepped load in "
                         f"({lo:.6g}, {hi:.6g}): the held load {loading.fixed:g} cannot be carried")
    start = float(zeros[0])
    if side == "compression":
        return ControlledPath(geometry, material, loading.control, loading.fixed, start,
                              lo + margin * (start - lo), n, loading)
    # V̄, Q̄ and n̄ stay real and positive up to the next zero of the stepped load
    stop = float(zeros[1]) if zeros.size > 1 and loading.control in ("V", "Q", "gas") else hi
    return ControlledPath(geometry, material, loading.control, loading.fixed, start,
                          stop - margin * (stop - start), n, loading)


# --- the m = 0 increment under each control ----------------------------------------------------------------------
def inner_impedance_m0(P: float, r_i: float, mechanical: str, reservoir: float = 0.0) -> float:
    """Z_11 of the inner face for m = 0, rΣ_rr = Z_11 U_r: the follower pressure gives -2P̄ (eq.
    initial-target-condition at M = 0); the gas adds the pressure increment δP̄ = -P̄ δv̄/(v̄ + v̄_res) of
    P̄ (v̄ + v̄_res) = n̄ with δv̄ = 3 r_i^2 U_r, i.e. Z_11 = P̄ (3 v̄/(v̄ + v̄_res) - 2): -2P̄ for v̄_res -> ∞
    (pressure control), +P̄ for v̄_res = 0 (the gas alone); volume control instead holds U_r(r_i) = 0."""
    if mechanical == "P":
        return -2.0 * P
    v = r_i**3
    return P * (3.0 * v / (v + reservoir) - 2.0)


def scene_path(scene, side: str):
    """The scene's loading path on one side, whatever its control (`path_under` with the scene's parts)."""
    ld = scene.loading
    return path_under(ld, scene.geometry, scene.material, side, ld.lambda_range, scene.numerics.quadrature_points)


def m0_terms(state: radial.RadialState, n: int = radial.DEFAULT_QUADRATURE) -> tuple[float, float, float, float]:
    """(A1, A2, B1, B2) of the m = 0 Stroh system on a radial state, from the rows of `stroh.stroh_matrix` at M = 0.

    With U_r = a (r_i/r)^2 (row G-U) and rΔ_r = δq/r (row G-w: δq = r^2 Δ_r is the increment of Q̄), rows G-s1
    and G-Φ, r(rΣ_rr)' = G_30 U_r + G_32 rΔ_r + rΣ_rr and rΦ' = G_50 U_r + G_52 rΔ_r, integrate to
    rΣ_rr(r_o)/r_o = rΣ_rr(r_i)/r_i + a A1 + δq A2 and Φ(r_m) - Φ(r_i) = a B1 + δq B2."""
    g, mat = state.geometry, state.material
    r_i = state.r_i
    A1 = A2 = B1 = B2 = 0.0
    layers = [("de", state.r_i, state.r_m, 1.0, mat.Gd)] if g.has_de_layer else []
    if g.has_elastic_layer:
        layers.append(("elastic", state.r_m, state.r_o, mat.mu_ratio, mat.Ge))
    x, w = radial.legendre_rule(n)
    for layer, a, b, mu, gent in layers:
        r = a + 0.5 * (b - a) * (x + 1.0)
        weight = 0.5 * (b - a) * w
        R = state.reference_radius(r)
        # each layer on its own side of the interface
        R = np.clip(R, g.R_i, g.R_m) if layer == "de" else np.clip(R, g.R_m, g.R_o)
        lam = state.hoop_stretch(R)
        d = state.true_field(R) if layer == "de" else np.zeros_like(r)
        G = stroh.stroh_matrix(0.0, lam, d, state.radial_stress(R), mu, gent)
        u = (r_i / r) ** 2
        A1 += np.sum(weight * G[:, 3, 0] * u / r**2)
        if layer == "de":
            A2 += np.sum(weight * G[:, 3, 2] / r**3)
            B1 += np.sum(weight * G[:, 5, 0] * u / r)
            B2 += np.sum(weight * G[:, 5, 2] / r**2)
    return float(A1), float(A2), float(B1), float(B2)


def m0_determinant(lambda_i, loading: Loading, geometry: Geometry, material: Material,
                   n: int = radial.DEFAULT_QUADRATURE) -> np.ndarray:
    """The determinant of the m = 0 incremental problem at the states of the loading's path, under its held
    pair of loads: it vanishes where that pair admits a radially symmetric bifurcation.

    Unknowns a = U_r(r_i), δq = r^2 Δ_r, Φ(r_i) (Φ(r_m) = 0 gauges the potential) and, under volume control,
    rΣ_rr(r_i); conditions rΣ_rr(r_o) = 0 and, per control: pressure or gas, rΣ_rr(r_i) = Z_11 a
    (`inner_impedance_m0`); volume, a = 0; voltage, Φ(r_i) = Φ(r_m) = 0; charge, δq = 0 (the total charge on
    the electrodes is fixed) with Φ(r_i) free.  Hence, with z = Z_11/r_i + A1 (`m0_terms`):
    pressure/gas with voltage z B2 - A2 B1, with charge z; volume B2 (voltage) or 1 (charge), never 0."""
    values = states(np.atleast_1d(np.asarray(lambda_i, float)), loading, geometry, material, n)
    voltage = loading.electrical == "V" and geometry.has_de_layer
    out = []
    for lam, V, P in zip(values["lambda_i"], values["V"], values["P"]):
        state = radial.RadialState(float(lam), float(V), geometry, material, n)
        A1, A2, B1, B2 = m0_terms(state, n)
        if loading.mechanical == "volume":
            out.append(B2 if voltage else 1.0)
            continue
        z = inner_impedance_m0(float(P), state.r_i, loading.mechanical, loading.reservoir) / state.r_i + A1
        out.append(z * B2 - A2 * B1 if voltage else z)
    return np.array(out)
