"""Time integration of the viscoelastic radial problem (reproduction.physics.history)."""

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from reproduction.errors import InputError
from reproduction.physics import controls, history, impedance, radial, viscous
from reproduction.scene import Geometry, Loading, Material

GEOMETRY = Geometry(td=0.9, te=0.95)
MATERIAL = Material(mu_ratio=1.0, Gd=50.0, Ge=50.0)
MODEL = viscous.Viscoelastic(de=[(2.0, 1.0)], coating=[(1.0, 5.0)])
CSV = Path(__file__).resolve().parents[2] / "docs" / "data" / "viscous_convergence.csv"


PRESSURE_CONTROL = Loading(control="P", V=0.05)


def run(points, loading=PRESSURE_CONTROL, model=MODEL, **kw):
    return history.integrate(GEOMETRY, MATERIAL, model, loading, history.load_history(points), **kw)


def test_fast_history_follows_the_summed_moduli():
    """A ramp 1e8 times faster than every τ: the elastic solution with μ + Σμ_k (the project's radial solver)."""
    res = run([[0.0, 0.0], [1e-8, 0.15]], tol=1e-7)
    scale = MODEL.scale
    want = radial.equilibria(0.15 / scale, 0.05 / math.sqrt(scale), GEOMETRY, MODEL.summed(MATERIAL))[0]
    assert abs(res.lambda_i[-1] - want) < 1e-6


def test_slow_history_follows_the_equilibrium_moduli():
    """A ramp 1e7 times slower than every τ: the elastic solution with μ alone, at the end and half way."""
    res = run([[0.0, 0.0], [1e7, 0.15]], tol=1e-7)
    assert abs(res.lambda_i[-1] - radial.equilibria(0.15, 0.05, GEOMETRY, MATERIAL)[0]) < 1e-6
    k = np.searchsorted(res.t, 0.5e7)
    P_k = 0.15 * res.t[k] / 1e7
    assert abs(res.lambda_i[k] - radial.equilibria(P_k, 0.05, GEOMETRY, MATERIAL)[0]) < 1e-6


def test_zero_branch_moduli_reproduce_the_elastic_answers():
    model = viscous.Viscoelastic(de=[(0.0, 1.0)])
    res = run([[0.0, 0.0], [2.0, 0.12], [5.0, 0.12]], model=model)
    for t, lam, P in zip(res.t[1:], res.lambda_i[1:], res.P[1:]):
        assert abs(P - np.interp(t, [0.0, 2.0, 5.0], [0.0, 0.12, 0.12])) < 1e-12
        assert abs(lam - radial.equilibria(P, 0.05, GEOMETRY, MATERIAL)[0]) < 1e-10
    assert np.all(res.dissipated == 0.0)


def test_charge_and_volume_controls_reproduce_the_elastic_answers():
    """Zero branch moduli under the other controls: the charge at a held pressure (`controls.equilibria_under`), and a
    prescribed cavity volume (λ_i = v^(1/3)/R_i, P̄ from `radial.pressure`)."""
    model = viscous.Viscoelastic(de=[(0.0, 1.0)])
    res = run([[0.0, 0.0], [1.0, 0.2]], loading=Loading(control="Q", P=0.05), model=model, n=8)
    want = controls.equilibria_under(Loading(control="Q", P=0.05, Q=0.2), GEOMETRY, MATERIAL)[0]
    assert abs(res.lambda_i[-1] - want) < 1e-10 and res.Q[-1] == pytest.approx(0.2, abs=1e-14)
    v0 = GEOMETRY.R_i**3
    res = run([[0.0, v0], [1.0, 2.0 * v0]], loading=Loading(control="volume", V=0.05, volume=1.0), model=model, n=8)
    assert abs(res.lambda_i[-1] - 2.0 ** (1.0 / 3.0)) < 1e-14
    assert abs(res.P[-1] - radial.pressure(2.0 ** (1.0 / 3.0), 0.05, GEOMETRY, MATERIAL)) < 1e-10


def test_dissipation_is_never_negative_and_closes_the_energy_balance():
    """Under pressure alone: the work of the pressure = stored energy (every spring) + dissipated energy."""
    loading = Loading(control="P", V=0.0)
    res = run([[0.0, 0.0], [1.0, 0.15], [6.0, 0.15]], loading=loading, tol=1e-6, n=8)
    assert np.all(np.diff(res.dissipated) >= 0.0) and res.dissipated[-1] > 1e-3
    v = (res.lambda_i * GEOMETRY.R_i) ** 3
    work = np.sum(0.5 * (res.P[1:] + res.P[:-1]) * np.diff(v))
    grid = viscous.wall_grid(GEOMETRY, MATERIAL, MODEL, 8)
    lam = viscous.node_values(res.lambda_i[-1], grid)
    energy = lambda lam_e, mu, G: -0.5 * mu * G * np.log(1.0 - (2 * lam_e**2 + lam_e**-4 - 3.0) / G)
    mu_eq = np.where(grid.in_de, 1.0, MATERIAL.mu_ratio)
    stored = energy(lam, mu_eq, grid.G) + np.sum(energy(viscous.branch_stretch(lam, res.s_final), grid.mu, grid.G),
                                                 axis=0)
    stored = 3.0 * np.sum(grid.w * grid.R**2 * stored)
    assert abs(work - stored - res.dissipated[-1]) < 1e-3 * work


def test_radau_integration_agrees_on_a_creep_case():
    """An independent integration: solve_ivp(Radau) on the ODE for s with λ_i from the balance at frozen s."""
    points = [[0.0, 0.0], [0.5, 0.12], [2.0, 0.12], [8.0, 0.12]]
    tol = 1e-6
    res = run(points, tol=tol, n=6)
    stepper = history.Stepper(GEOMETRY, MATERIAL, MODEL, Loading(control="P", V=0.05), history.load_history(points),
                              6)
    shape = stepper.grid.shape
    guess = [res.lambda_i[0]]

    def rhs(t, y):
        s = y.reshape(shape)
        guess[0] = stepper.frozen(guess[0], s, t)
        return viscous.evolution_rate(viscous.node_values(guess[0], stepper.grid), s, stepper.grid).ravel()

    times = [0.5, 2.0, 8.0]
    ref = solve_ivp(rhs, (0.0, 8.0), np.zeros(np.prod(shape)), method="Radau", rtol=1e-10, atol=1e-12,
                    t_eval=times, first_step=1e-3)
    for t, y in zip(times, ref.y.T):
        lam_ref = stepper.frozen(np.interp(t, res.t, res.lambda_i), y.reshape(shape), t)
        k = int(np.argmin(np.abs(res.t - t)))
        assert abs(res.t[k] - t) < 1e-12
        assert abs(res.lambda_i[k] - lam_ref) < 10 * tol


def test_creep_under_a_held_pressure_snaps_as_an_event():
    """A pressure between the relaxed and the instantaneous maxima: held, the balloon creeps to the fold."""
    loading = Loading(control="P", V=0.0)
    relaxed = radial.pressure_limit_points(0.0, GEOMETRY, MATERIAL)[0].P
    glassy = radial.pressure_limit_points(0.0, GEOMETRY, MODEL.summed(MATERIAL))[0].P * MODEL.scale
    held = 0.5 * (relaxed + glassy)
    res = run([[0.0, 0.0], [0.01, held], [100.0, held]], loading=loading, n=6, tol=1e-5)
    snap = [e for e in res.events if e.kind == "snap-through"]
    assert len(snap) == 1 and 0.01 < snap[0].t < 100.0
    assert abs(snap[0].P - held) < 1e-4 * held  # the fold carries the held pressure when it is met
    assert res.t[-1] == pytest.approx(snap[0].t)


def test_overload_beyond_every_equilibrium_is_an_event():
    res = run([[0.0, 0.0], [1e-3, 2.0]], loading=Loading(control="P", V=0.0), n=8)
    assert res.events and res.events[0].kind == "snap-through"


def test_voltage_creep_reaches_breakdown_as_an_event():
    """A held voltage: the wall thins as it creeps and the field at the inner electrode reaches Ē_B0 later."""
    points = [[0.0, 0.0], [0.5, 0.3], [5.0, 0.3]]
    field = lambda r: r.Q / (r.lambda_i * GEOMETRY.R_i) ** 2
    free = run(points, loading=Loading(control="V", P=0.05), n=8)
    k = int(np.searchsorted(free.t, 0.5))
    E_B0 = 0.5 * (field(free)[k] + field(free)[-1])
    res = run(points, loading=Loading(control="V", P=0.05, breakdown=E_B0), n=8)
    events = [e for e in res.events if e.kind == "breakdown"]
    assert len(events) == 1 and 0.5 < events[0].t < 5.0
    e = events[0]
    assert abs(e.V * radial.charge_per_voltage(e.lambda_i, GEOMETRY) / (e.lambda_i * GEOMETRY.R_i) ** 2 - E_B0) < 1e-6
    assert abs(e.t - np.interp(E_B0, field(free)[k:], free.t[k:])) < 1e-3 * e.t


@pytest.mark.parametrize("points, words", [([[0.0, 0.0], [0.0, 1.0]], "increasing"),
                                           ([[1.0, 0.0], [0.5, 1.0]], "increasing"),
                                           ([[0.0, math.nan], [1.0, 1.0]], "NaN"),
                                           ([[0.0, 1.0]], "two"), ("abc", "pairs")])
def test_bad_histories_raise_one_line(points, words):
    with pytest.raises(InputError, match=words) as caught:
        history.load_history(points)
    assert "\n" not in str(caught.value)


def test_convergence_table_shows_the_stated_orders():
    """The CSV of benchmarks/viscous_convergence.py: the error falls with tol and with the wall quadrature."""
    rows = list(csv.DictReader(line for line in CSV.open() if not line.startswith("#")))
    tol = [r for r in rows if r["study"] == "time"]
    quad = [r for r in rows if r["study"] == "quadrature"]
    errors = [float(r["error"]) for r in sorted(tol, key=lambda r: -float(r["tol"]))]
    assert len(errors) >= 3 and errors[-1] < errors[0] / 10
    for r in tol:
        assert float(r["error"]) < 10 * float(r["tol"])
    q_errors = [float(r["error"]) for r in sorted(quad, key=lambda r: int(r["n"]))]
    assert q_errors[-1] < 1e-9 and q_errors[0] > q_errors[-1]
    doc = (CSV.parents[1] / "viscoelastic.md").read_text(encoding="utf-8")
    for r in tol:
        assert f"| {float(r['tol']):g} | {r['steps']} | {float(r['error']):.2e} |" in doc, r
    for r in quad:
        assert f"| {r['n']} | {float(r['error']):.1e} |" in doc, r


def _summed_root(m, lo, hi):
    """The first bifurcation of mode m of the elastic wall with the summed moduli (the project's impedance code)."""
    summed = MODEL.summed(MATERIAL)
    f = lambda lam: impedance.bifurcation_function(impedance.wall_states(np.array([lam]), 0.0, GEOMETRY, summed), m)[0]
    grid = np.linspace(hi, lo, 31)
    values = [f(x) for x in grid]
    k = next(i for i in range(30) if np.sign(values[i]) != np.sign(values[i + 1]))
    return brentq(f, grid[k + 1], grid[k], xtol=1e-13)


def test_fast_compression_bifurcates_at_the_summed_moduli_threshold():
    """A compression 1e6 times faster than every τ: each mode's first bifurcation of the instantaneous state is
    the elastic one with μ + Σμ_k, located in time."""
    res = run([[0.0, 0.0], [1e-6, -0.6]], loading=Loading(control="P", V=0.0), n=10, tol=1e-7,
              bifurcation=history.bifurcation_watch([3, 4]))
    found = {e.m: e for e in res.events if e.kind == "bifurcation"}
    assert set(found) == {3, 4} and found[4].t < found[3].t
    for m in (3, 4):
        assert abs(found[m].lambda_i - _summed_root(m, 0.85, 0.995)) < 1e-6
        assert abs(found[m].P - (-0.6) * found[m].t / 1e-6) < 1e-6


def test_instantaneous_state_is_consistent_with_the_viscous_balance():
    """With a crept (non-uniform) viscous field frozen: the radial traction of the two layers meets at r_m, and the
    m = 0 bifurcation function vanishes at the fold of the frozen balance P̄(λ_i; s)."""
    points = [[0.0, 0.0], [1.0, 0.15], [2.0, 0.15]]
    res = run(points, n=10)
    stepper = history.Stepper(GEOMETRY, MATERIAL, MODEL, Loading(control="P", V=0.05), history.load_history(points),
                              10)
    s = res.s_final
    assert np.ptp(s[0, stepper.grid.in_de]) > 1e-3  # the field varies through the wall
    P = lambda lam: viscous.state_pressure(lam, 0.05, s, stepper.grid)
    dP = lambda lam: (P(lam * (1 + 1e-7)) - P(lam * (1 - 1e-7))) / (2e-7 * lam)
    fold = brentq(dP, 1.2, 2.5, xtol=1e-13)
    g0 = lambda lam: float(impedance.bifurcation_function(history.instantaneous_states(lam, s, stepper), 0)[0])
    root = brentq(g0, fold * (1 - 1e-3), fold * (1 + 1e-3), xtol=1e-13)
    assert abs(root - fold) < 1e-7
    w = history.instantaneous_states(1.4, s, stepper)
    ends = []
    for layer in ("de", "elastic"):
        span = impedance.layer_span(w, layer)
        x, h = impedance.step_nodes(span[0], span[1], np.array([64]))
        ends.append(impedance.layer_profile(w, x, h, layer, span[2])[2][0, -1])
    assert abs(ends[0] - ends[1]) < 1e-10


# --- the scene and the history ask --------------------------------------------------------------------------------
SCENE = """
name = "creep"
asks = ["history"]
[geometry]
td = 0.9
te = 0.95
[material]
Gd = 50.0
Ge = 50.0
[material.viscous]
branches = [{mu = 2.0, tau = 1.0}]
coating_branches = [{mu = 1.0, tau = 5.0}]
quadrature = 8
[loading]
control = "P"
V = 0.05
history = [[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]]
"""


def test_history_ask_answers_the_integration_of_the_scene():
    from reproduction.pipeline import history as history_ask
    from reproduction.pipeline import report
    from reproduction.scene import Scene

    scene = Scene.from_toml(SCENE)
    assert Scene.from_toml(scene.to_toml()) == scene
    answer = history_ask.history_answer(scene)
    direct = run([[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]], n=8)
    assert answer["final"]["lambda_i"] == pytest.approx(direct.lambda_i[-1], abs=1e-12)
    rows = report.tables({"history": answer})["history"]
    assert len(rows) == direct.t.size and rows[-1]["t"] == pytest.approx(2.0)


@pytest.mark.parametrize("change, words", [
    ("branches = [{mu = 2.0, tau = 1.0}]", "branches = [{mu = 2.0, tau = -1.0}]"),
    ("branches = [{mu = 2.0, tau = 1.0}]", "branches = [{mu = -2.0, tau = 1.0}]"),
    ("history = [[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]]", "history = [[0.0, 0.0], [0.5, 0.12], [0.4, 0.12]]"),
    ("history = [[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]]", "history = [[0.0, 0.0]]"),
    ("branches = [{mu = 2.0, tau = 1.0}]", "preset = \"vhb\""),
])
def test_bad_viscous_scenes_raise_one_line(change, words):
    from reproduction.scene import Scene

    with pytest.raises(InputError) as caught:
        Scene.from_toml(SCENE.replace(change, words))
    assert "\n" not in str(caught.value)


def test_presets_convert_to_ratios_of_the_equilibrium_modulus():
    from reproduction.scene.viscous import PRESETS, ViscousSettings

    vs = ViscousSettings(preset="vhb4910-wang2016")
    assert vs.branches[0] == pytest.approx((26.06 / 15.36, 0.607))
    assert not PRESETS["vhb4910-wang2016"].verified
