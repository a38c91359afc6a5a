"""Charge, gas and volume control: the same states, other paths, and the m = 0 increment of each."""

import dataclasses
import json

import numpy as np
import pytest
from scipy.optimize import brentq

from reproduction import pipeline
from reproduction.errors import InputError
from reproduction.physics import controls, radial
from reproduction.scene import FemSettings, Geometry, Loading, Material, Scene, StabilitySettings

GENT = Material()
DE = Geometry(0.9, 1.0)
BILAYER = (Geometry(0.9, 0.9), Material(mu_ratio=10.0))


def test_the_charge_is_r2_Dr_and_gives_the_voltage_and_the_field():
    """Q̄ = Q/(4π R_o^2 √(ε μ^d)) is radial's r^2 D_r: V = Q̄ (1/r_i - 1/r_m) = V̄ (R_m - R_i), Ē(r_i) = Q̄/r_i^2."""
    g, mat = BILAYER
    lam = np.array([0.9, 1.3, 2.2])
    values = controls.states(lam, Loading(control="P", V=0.3), g, mat)
    for k, x in enumerate(lam):
        s = radial.state_at_stretch(x, 0.3, g, mat)
        assert values["Q"][k] == pytest.approx(s.Q, rel=1e-14)
        assert values["Q"][k] * (1 / s.r_i - 1 / s.r_m) == pytest.approx(0.3 * (g.R_m - g.R_i), rel=1e-13)
        assert values["E"][k] == pytest.approx(s.true_field(g.R_i), rel=1e-13)
        assert values["volume"][k] == pytest.approx(s.r_i**3, rel=1e-14)


def loadings_through(lam, g, mat, reservoir=0.7):
    """The state at λ_i = lam under V̄ = 0.3, and a loading of every control whose path passes through it."""
    base = controls.state_at(lam, Loading(control="P", V=0.3), g, mat)
    P, Q, v = base["P"], base["Q"], float(radial.cavity_volume(lam, g))
    n = P * (v + reservoir)
    return base, [Loading(control="P", V=0.3, P=P), Loading(control="P", Q=Q, P=P), Loading(control="V", P=P, V=0.3),
                  Loading(control="Q", P=P, Q=Q), Loading(control="gas", V=0.3, gas_amount=n, reservoir=reservoir),
                  Loading(control="gas", Q=Q, gas_amount=n, reservoir=reservoir),
                  Loading(control="volume", V=0.3, volume=v), Loading(control="volume", Q=Q, volume=v),
                  Loading(control="V", gas_amount=n, reservoir=reservoir, V=0.3),
                  Loading(control="Q", gas_amount=n, reservoir=reservoir, Q=Q)]


@pytest.mark.parametrize("g, mat", [BILAYER, (DE, GENT)])
def test_the_same_state_under_every_control(g, mat):
    """P̄, V̄, Q̄ (and Ē, v̄_cav) agree at a given λ_i whatever the control, and every control's equilibria at the
    loads of that state contain it."""
    base, loadings = loadings_through(1.3, g, mat)
    for ld in loadings:
        state = controls.state_at(1.3, ld, g, mat)
        for key in ("P", "V", "Q", "E"):
            assert state[key] == pytest.approx(base[key], rel=1e-11), (ld.control, ld.electrical, key)
        roots = controls.equilibria_under(ld, g, mat)
        assert np.min(np.abs(roots - 1.3)) < 1e-10, (ld.control, ld.mechanical, ld.electrical, roots)


def test_the_paper_controls_are_the_radial_solution():
    """Under P̄ and V̄ the controls' limit points and equilibria are radial's (same functions, same roots)."""
    g, mat = BILAYER
    for ours, theirs in ((controls.limit_points(Loading(control="P", V=0.3), g, mat),
                          radial.pressure_limit_points(0.3, g, mat)),
                         (controls.limit_points(Loading(control="V", P=0.06), g, mat),
                          radial.voltage_limit_points(0.06, g, mat))):
        assert [p["kind"] for p in ours] == [p.kind for p in theirs]
        for a, b in zip(ours, theirs):
            assert (a["lambda_i"], a["P"], a["V"]) == pytest.approx((b.lambda_i, b.P, b.V), rel=1e-12)
    roots = controls.equilibria_under(Loading(control="P", V=0.3, P=0.05), g, mat)
    np.testing.assert_allclose(roots, radial.equilibria(0.05, 0.3, g, mat), rtol=1e-12)


M0_CASES = {
    "DE, pressure at V": (DE, GENT, Loading(control="P", V=0.3)),
    "DE, voltage at P": (DE, GENT, Loading(control="V", P=0.02)),
    "DE, pressure at Q": (DE, GENT, Loading(control="P", Q=0.25)),
    "DE, charge at P": (DE, GENT, Loading(control="Q", P=0.0)),
    "DE, gas at V": (DE, GENT, Loading(control="gas", V=0.3, reservoir=0.5)),
    "DE, voltage at gas": (DE, GENT, Loading(control="V", gas_amount=0.05, reservoir=1.0)),
    "DE, volume at V": (DE, GENT, Loading(control="volume", V=0.3)),
    "bilayer, pressure at Q": (Geometry(0.8, 0.9), Material(mu_ratio=3.0), Loading(control="P", Q=0.25)),
    "bilayer, voltage at P": (Geometry(0.8, 0.9), Material(mu_ratio=3.0), Loading(control="V", P=0.02)),
    "bilayer, gas at Q": (Geometry(0.8, 0.9), Material(mu_ratio=3.0), Loading(control="gas", Q=0.25, reservoir=2.0)),
    "elastic, pressure": (Geometry(1.0, 0.8), GENT, Loading(control="P")),
    "elastic, gas": (Geometry(1.0, 0.8), GENT, Loading(control="gas", reservoir=0.5)),
}


@pytest.mark.parametrize("name", M0_CASES)
def test_the_m0_increment_bifurcates_at_the_limit_points_of_the_control(name):
    """The m = 0 incremental problem under each held pair (Stroh rows at M = 0 with the control's face and electrode
    conditions) is singular exactly at the limit points of the stepped load along the path: to 1e-8 in λ_i."""
    g, mat, ld = M0_CASES[name]
    path = controls.path_under(ld, g, mat, "extension")
    top = min(path.end, 4.0)
    lam = np.linspace(path.start + 1e-6, top, 160)
    D = controls.m0_determinant(lam, ld, g, mat)
    cells = np.nonzero(np.sign(D[:-1]) * np.sign(D[1:]) < 0)[0]
    roots = [brentq(lambda x: controls.m0_determinant(x, ld, g, mat)[0], lam[k], lam[k + 1], xtol=1e-13)
             for k in cells]
    expected = [p["lambda_i"] for p in controls.limit_points(ld, g, mat) if path.start < p["lambda_i"] < top]
    assert len(roots) == len(expected)
    assert np.allclose(roots, expected, atol=1e-8, rtol=0)
    if ld.control == "volume":
        assert not expected  # a prescribed volume never lets the sphere snap


def test_thin_neo_hookean_membrane_under_charge_and_voltage():
    """Thin neo-Hookean DE membrane at P̄ = 0, by hand: Q̄^2 = R^4 (λ^6 - 1), monotone (no snap under charge
    control), and V̄ = Q̄/(R^2 λ^4) with its maximum √3/4^(2/3) at λ = 4^(1/6); errors fall like the thickness."""
    errors = []
    for h in (1e-2, 1e-3):
        g = Geometry(1 - h, 1.0)
        lam = np.array([1.1, 1.5, 2.0])
        Q2 = controls.states(lam, Loading(control="Q"), g, Material.neo_hookean())["Q"] ** 2
        peak = controls.limit_points(Loading(control="V"), g, Material.neo_hookean())[0]
        errors.append((np.max(np.abs(Q2 / g.R_i**4 / (lam**6 - 1) - 1)), abs(peak["lambda_i"] - 4 ** (1 / 6)),
                       abs(peak["V"] / (3**0.5 / 4 ** (2 / 3)) - 1)))
        assert controls.limit_points(Loading(control="Q"), g, Material.neo_hookean()) == []
    assert max(errors[1]) < 1e-3
    assert all(b < a / 5 for a, b in zip(*errors))


def test_charge_control_removes_the_snap_through_of_the_DE_monolayer():
    """t^d = 0.9, t^e = 1, P̄ = 0: Q̄(λ_i) increases along the whole path while V̄(λ_i) has its maximum."""
    charged = Loading(control="Q", P=0.0)
    path = controls.path_under(charged, DE, GENT, "extension")
    Q = controls.states(np.linspace(path.start + 1e-9, path.end, 2000), charged, DE, GENT)["Q"]
    assert np.all(np.diff(Q) > 0) and controls.limit_points(charged, DE, GENT) == []
    peak = controls.limit_points(Loading(control="V", P=0.0), DE, GENT)[0]
    assert peak["kind"] == "maximum"
    assert (peak["lambda_i"], peak["V"]) == pytest.approx((1.300699, 0.688821), abs=1e-6)


def test_the_pressure_maximum_moves_under_charge_control():
    """From the same pressure-free state (V̄ = 0.3), holding its charge instead of its voltage raises and delays the
    pressure maximum: the field falls as the wall thins at fixed charge, rises at fixed voltage.  Thin neo-Hookean
    membrane by hand: P ∝ λ^-1 - λ^-7 - V̄^2 λ at fixed V̄, λ^-1 - λ^-7 (1 + Q̃^2) at fixed Q̃ = Q̄/R^2 = V̄ λ_V^4,
    so λ_max^6 = 7 (1 + Q̃^2); the Gent t^d = 0.9 balloon moves the same way."""
    h = 1e-3
    g, nh = Geometry(1 - h, 1.0), Material.neo_hookean()
    V = 0.3
    start = controls.path_under(Loading(control="P", V=V), g, nh, "extension").start
    Q0 = controls.state_at(start, Loading(control="P", V=V), g, nh)["Q"]
    at_Q = controls.limit_points(Loading(control="P", Q=Q0), g, nh)[0]
    at_V = controls.limit_points(Loading(control="P", V=V), g, nh)[0]
    lam_V = brentq(lambda x: x**-1 - x**-7 - V**2 * x, 1.0001, 1.5)
    assert start == pytest.approx(lam_V, abs=5 * h * (lam_V - 1))
    assert at_Q["lambda_i"] == pytest.approx((7 * (1 + (V * lam_V**4) ** 2)) ** (1 / 6), abs=h)
    assert at_V["lambda_i"] == pytest.approx(brentq(lambda x: -x**-2 + 7 * x**-8 - V**2, 1.0, 2.0), abs=h)
    # Gent, t^d = 0.9: the numbers of docs/incremental.md §10
    start = controls.path_under(Loading(control="P", V=V), DE, GENT, "extension").start
    Q0 = controls.state_at(start, Loading(control="P", V=V), DE, GENT)["Q"]
    at_Q = controls.limit_points(Loading(control="P", Q=Q0), DE, GENT)[0]
    at_V = controls.limit_points(Loading(control="P", V=V), DE, GENT)[0]
    assert (at_V["lambda_i"], at_V["P"]) == pytest.approx((1.405260, 0.105858), abs=1e-6)
    assert (at_Q["lambda_i"], at_Q["P"]) == pytest.approx((1.473251, 0.130033), abs=1e-6)
    assert at_Q["P"] > at_V["P"] and at_Q["lambda_i"] > at_V["lambda_i"]


def test_gas_control_between_pressure_and_volume_control():
    """v̄_res -> ∞: the gas amount's limit point tends to the pressure maximum like 1/v̄_res and the m = 0 face
    impedance to -2P̄.  v̄_res -> 0: the stiffest gas, Z_11 = +P̄, not the volume constraint U_r(r_i) = 0; it has no
    snap-through where P̄ v̄_cav increases along the path (V̄ <= 0.2 here), as under volume control, but at V̄ = 0.3
    the pressure falls to 0 at λ_i = 4.19 and the gas alone snaps at the maximum of P̄ v̄_cav."""
    peak = controls.limit_points(Loading(control="P", V=0.3), DE, GENT)[0]["lambda_i"]
    gaps = [controls.limit_points(Loading(control="gas", V=0.3, reservoir=v), DE, GENT)[0]["lambda_i"] - peak
            for v in (1e3, 1e5)]
    assert 0 < gaps[1] < 1.5e-5 and gaps[1] == pytest.approx(gaps[0] / 100, rel=0.01)
    assert controls.inner_impedance_m0(0.1, 1.2, "gas", 1e12) == pytest.approx(-0.2, rel=1e-10)
    assert controls.inner_impedance_m0(0.1, 1.2, "gas", 0.0) == pytest.approx(0.1, rel=1e-14)
    for V in (0.0, 0.1, 0.2):
        assert controls.limit_points(Loading(control="gas", V=V), DE, GENT) == []
        assert controls.limit_points(Loading(control="volume", V=V), DE, GENT) == []
    (alone,) = controls.limit_points(Loading(control="gas", V=0.3), DE, GENT)
    assert alone["kind"] == "maximum" and alone["lambda_i"] == pytest.approx(2.891159, abs=1e-6)
    assert controls.path_under(Loading(control="gas", V=0.3), DE, GENT, "extension").end < 4.19


def test_bifurcations_m_ge_1_belong_to_the_states():
    """m >= 1 is unchanged by the control: charge and voltage control at P̄ = 0 sweep the same states, and the
    pipeline finds the same necking (m = 1) on both paths."""
    answers = []
    for ld in (Loading(control="V", P=0.0), Loading(control="Q", P=0.0)):
        scene = Scene(DE, GENT, ld, asks=("stability",), stability=StabilitySettings(modes=(1,)))
        answers.append(pipeline.run(scene, quiet=True)["stability"]["extension"]["critical"])
    assert answers[0]["m"] == answers[1]["m"] == 1
    assert answers[1]["lambda_i"] == pytest.approx(answers[0]["lambda_i"], abs=1e-9)
    assert answers[1]["V"] == pytest.approx(answers[0]["V"], rel=1e-9)


def test_pipeline_answers_carry_every_load():
    g, mat = BILAYER
    scene = Scene(g, mat, Loading(control="gas", Q=0.4, gas_amount=0.5, reservoir=1.0),
                  asks=("fundamental", "limit_points"))
    answer = pipeline.run(scene, quiet=True)
    solutions = answer["fundamental"]["solutions"]
    assert solutions and all(s["gas"] == pytest.approx(0.5, rel=1e-12) and s["Q"] == pytest.approx(0.4, rel=1e-12)
                             for s in solutions)
    assert set(answer["fundamental"]["curve"]) == {"lambda_i", "P", "V", "Q", "E", "volume", "gas"}
    assert answer["limit_points"]["control"] == "gas"


@pytest.mark.parametrize("make, words", [
    (lambda: Loading(control="V", Q=0.1), "control V steps the voltage"),
    (lambda: Loading(V=0.2, Q=0.1), "not both"),
    (lambda: Loading(gas_amount=1.0), "does not apply"),
    (lambda: Loading(control="gas", P=0.1), "follows from the gas amount"),
    (lambda: Loading(reservoir=1.0), "only applies to gas"),
    (lambda: Loading(control="gas", reservoir=-1.0), ">= 0"),
    (lambda: Loading(control="volume", volume=0.0), "positive"),
    (lambda: Loading(Q=float("nan")), "number"),
    (lambda: Loading(control="gas", gas_amount=float("inf")), "finite"),
    (lambda: Scene(Geometry(1.0, 0.8), loading=Loading(control="Q")), "needs a DE layer"),
    (lambda: Scene(DE, loading=Loading(control="Q", gas_amount=0.2), asks=("fem",)), "is not built"),
    (lambda: Scene(DE, loading=Loading(control="P", Q=0.2), asks=("postbuckling",)), "is not built"),
    (lambda: Scene(DE, loading=Loading(control="Q"), asks=("fem",), fem=FemSettings(model="3d")), "is not built"),
    (lambda: controls.equilibria_under(Loading(control="gas", V=0.1), DE, GENT), "needs the load"),
    (lambda: controls.path_under(Loading(control="gas"), DE, GENT, "compression"), "runs on the side"),
])
def test_bad_controls_are_refused_with_a_reason(make, words):
    with pytest.raises(InputError, match=words):
        make()


def test_the_new_loads_round_trip_through_scene_files():
    scene = Scene(DE, GENT, Loading(control="V", gas_amount=0.3, reservoir=2.0, breakdown=3.0, breakdown_exponent=1.0))
    for text, read in ((scene.to_toml(), Scene.from_toml), (scene.to_json(), Scene.from_json)):
        assert read(text) == scene
    assert dataclasses.replace(scene.loading, control="Q").fixed == 0.3 and scene.loading.sides == ("extension",)


def test_the_command_line_takes_the_controls(capsys):
    """`--Q` loads by pressure at fixed charge, `--P 0 --control Q` by charge at fixed pressure, `--breakdown`
    adds the failure (type III: at fixed charge the field Q̄/r_i^2 only falls as the balloon inflates, so a
    field below the start's survives the snap); a conflicting pair of loads exits with code 2 and one line."""
    from reproduction.cli import main

    assert main(["snap", "--td", "0.9", "--te", "1", "--P", "0", "--control", "Q", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["limit_points"] == []
    assert main(["snap", "--td", "0.9", "--te", "1", "--Q", "0.2883386430948519", "--breakdown", "1", "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert answer["limit_points"][0]["lambda_i"] == pytest.approx(1.473251, abs=1e-6)
    assert answer["failure"]["extension"]["type"] == "III"
    assert answer["failure"]["extension"]["critical_breakdown"]["before_snap"] == pytest.approx(0.342672, abs=1e-6)
    assert main(["fundamental", "--td", "0.9", "--te", "1", "--V", "0.3", "--Q", "0.1", "--P", "0"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
