"""Phase boundaries traced in a scene parameter (reproduction.boundaries.trace, .codim2): the traced roots against
independent fresh searches, the mode switches, the turn of Fig. 7 (the critical coating), the limit-point curves,
the codimension-two curves, the parameter lens, and the errors."""

import numpy as np
import pytest

from reproduction.boundaries import codim2, trace
from reproduction.errors import InputError
from reproduction.physics import radial, stability, thresholds
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

GENT = Material()


def elastic(te=0.5, modes=tuple(range(1, 12))):
    """The Fig. 4 family: the Gent elastic monolayer in compression."""
    return Scene(Geometry(1.0, te), GENT, Loading(control="P", V=0.0, side="compression"), asks=("stability",),
                 stability=StabilitySettings(modes=modes))


def coated(te=0.99, electrical="passive-coating", mu_ratio=1.0, P=0.0):
    """The Fig. 7 family: the bilayer t^d = 0.9 inflated by the voltage at fixed P̄, m = 1."""
    return Scene(Geometry(0.9, te), Material(mu_ratio=mu_ratio), Loading(control="V", P=P, side="extension"),
                 asks=("stability",), stability=StabilitySettings(modes=(1,), electrical=electrical))


def fresh(scene, name, value, modes, side="compression"):
    s = trace.scene_at(scene, name, value)
    ld = s.loading
    path = stability.loading_path(s.geometry, s.material, ld.control, ld.fixed, side)
    return stability.first_root_table([path], modes, s.stability.electrical)[0]


@pytest.fixture(scope="module")
def fig4():
    """Modes 1-11 traced over t^e in [0.4, 0.75] (the plateau edge and the m = 2 window), with three values of
    t^e drawn at random visited exactly."""
    at = np.sort(np.random.default_rng(13).uniform(0.4, 0.75, 3))
    return at, trace.marginal(elastic(), "compression", "te", 0.4, 0.75, at=at)


def test_traced_roots_agree_with_fresh_searches(fig4):
    """At the random t^e the traced root of every mode is the first root a fresh search finds, to 1e-8 (the
    traced and the searched root are roots of the same function, each to 1e-10); m = 1 never bifurcates."""
    at, out = fig4
    assert not any(c["m"] == 1 for c in out["curves"])
    for te in at:
        expected = fresh(elastic(), "te", te, range(1, 12))
        assert np.isnan(expected[0])
        for curve in out["curves"]:
            traced = [p["lambda_i"] for p in curve["points"] if p["te"] == te]
            assert len(traced) == 1
            assert traced[0] == pytest.approx(expected[curve["m"] - 1], abs=1e-8)
        first = [e for e in out["envelope"] if e["te"] == te]
        assert len(first) == 1 and first[0]["m"] == int(np.nanargmax(expected)) + 1


def test_switches_are_located_where_the_two_roots_agree(fig4):
    """The envelope changes mode twice in [0.4, 0.75]: 9 -> 2 (the plateau edge, the paper's 0.45) and 2 -> 3
    (the end of the m = 2 window, the paper's 0.7).  At each located t^e the two modes' fresh roots agree to
    1e-8, and the traced curves agree with the claims' root-finding in t^e (brentq to 1e-5)."""
    _, out = fig4
    assert [(s["from"], s["to"]) for s in out["switches"]] == [(9, 2), (2, 3)]
    for s in out["switches"]:
        roots = fresh(elastic(), "te", s["te"], (s["from"], s["to"]))
        assert abs(roots[0] - roots[1]) < 1e-8
        assert s["lambda_i"] == pytest.approx(roots[0], abs=1e-8)
    edge, window = (s["te"] for s in out["switches"])
    assert edge == pytest.approx(0.45, abs=0.01) and window == pytest.approx(0.7, abs=0.02)
    assert edge == pytest.approx(0.442901, abs=2e-6) and window == pytest.approx(0.711221, abs=2e-6)
    assert out["jumps"] == [] and out["turns"] == []


def test_points_are_placed_densely_where_the_curves_bend(fig4):
    """Adaptive steps: the predictor misses by about trace.BEND, so the points crowd where λ_c(t^e) bends; every
    curve's points rise monotonically in t^e, and the envelope holds the switch points of both modes."""
    _, out = fig4
    m2 = next(c for c in out["curves"] if c["m"] == 2)
    te = np.array([p["te"] for p in m2["points"]])
    assert np.all(np.diff(te) > 0) and len(te) >= 8
    steps = np.diff(te)
    assert steps.max() > 1.5 * steps.min()                      # not a uniform grid
    assert sum(1 for e in out["envelope"] if e["te"] == out["switches"][0]["te"]) == 2


def test_turn_is_where_necking_disappears():
    """Fig. 7, passive-coating reading, μ^e = μ^d, P̄ = 0: the two m = 1 roots along the voltage path meet at
    t^e_c (a turn of the traced curve); the necking margin changes sign there, and t^e_c is the paper's 0.976 to
    its three digits.  It is a turn, not where the m = 1 root meets the voltage maximum: λ_i there is 2.158, the
    voltage maximum is at 1.308."""
    family = trace.Family(coated(), "extension", "te")
    te_c, lam = trace.locate_turn(family, 1, 0.97, 0.99)
    assert te_c == pytest.approx(0.976, abs=1e-3)
    assert thresholds.necking_margin(te_c - 1e-5, 0.9, 1.0, 0.0, "passive-coating") < 0.0
    assert thresholds.necking_margin(te_c + 1e-5, 0.9, 1.0, 0.0, "passive-coating") > 0.0
    snap = radial.voltage_limit_points(0.0, Geometry(0.9, te_c), Material(mu_ratio=1.0))[0]
    assert lam == pytest.approx(2.1582, abs=1e-3) and snap.lambda_i == pytest.approx(1.3077, abs=1e-3)
    out = trace.marginal(coated(), "extension", "te", 0.99, 0.97, modes=(1,))
    assert len(out["turns"]) == 1 and out["turns"][0]["te"] == pytest.approx(te_c, abs=1e-9)
    assert out["curves"][0]["ends"] == "turn"


def test_limit_curve_is_the_snap_through_of_each_wall():
    """V̄_max(t^e) of the Fig. 7 bilayer (μ^e/μ^d = 10, P̄ = 0) traced from t^e = 0.85 to 0.99: every traced point
    is the voltage maximum of `radial.voltage_limit_points` at its t^e, to 1e-9."""
    scene = Scene(Geometry(0.9, 0.95), Material(mu_ratio=10.0), Loading(control="V", P=0.0, side="extension"))
    out = trace.limit_curves(scene, "extension", "te", 0.85, 0.99)
    curve = next(c for c in out["curves"] if c["kind"] == "maximum")
    assert len(curve["points"]) >= 5 and out["turns"] == []
    for p in curve["points"][::4]:
        lp = radial.voltage_limit_points(0.0, Geometry(0.9, p["te"]), Material(mu_ratio=10.0))[0]
        assert p["lambda_i"] == pytest.approx(lp.lambda_i, abs=1e-9) and p["V"] == pytest.approx(lp.V, abs=1e-9)


def test_necking_meets_the_snap_through_at_a_small_pressure():
    """Grounded-interface reading, balloon A (t^e = 1): the m = 1 root comes just before the voltage maximum at
    P̄ = 0 and after it at P̄ = 0.06 (docs/incremental.md): the augmented system g_1 = ∂V̄²/∂λ_i = 0 puts the
    crossing at P̄ = 2.5e-4, where the fresh m = 1 root and the voltage maximum agree to 1e-8."""
    scene = coated(te=1.0, electrical="grounded-interface", mu_ratio=10.0)
    family = trace.Family(scene, "extension", "P")
    P, lam = trace.solve(family, "common", (1, trace.LOAD_KEY), 0.0, 1.3007)
    assert 0.0 < P < 1e-3
    g, mat = Geometry(0.9, 1.0), Material(mu_ratio=10.0)
    assert radial.voltage_limit_points(P, g, mat)[0].lambda_i == pytest.approx(lam, abs=1e-8)
    path = stability.loading_path(g, mat, "V", P, "extension")
    assert stability.first_roots([path], 1, "grounded-interface")[0] == pytest.approx(lam, abs=1e-8)


def test_codimension_two_curve_follows_the_critical_coating():
    """t^e_c traced as μ^e/μ^d goes from 1 to 10 (P̄ = 0, passive coating): a continuous curve whose end agrees
    with the critical coating computed independently at μ^e/μ^d = 10, to 1e-8; t^e_c hardly depends on μ^e/μ^d
    (docs/incremental.md: 0.97541 -> 0.97528)."""
    out = trace.codim2_curve(coated(te=0.9754), "extension", "te", "turn", (1,), "mu_ratio", 1.0, 10.0, 0.9754,
                             2.158)
    ends = out["points"][0], out["points"][-1]
    assert ends[1]["mu_ratio"] == pytest.approx(10.0, rel=1e-12) and len(out["points"]) >= 4
    assert ends[0]["te"] == pytest.approx(0.975405, abs=2e-6)
    assert ends[1]["te"] == pytest.approx(codim2.critical_coating(0.9, 10.0, 0.0, "passive-coating", xtol=1e-9),
                                          abs=1e-8)
    assert max(abs(p["te"] - ends[0]["te"]) for p in out["points"]) < 3e-4


def test_a_parameter_is_a_lens_on_the_scene():
    """A name resolves once to a lens that reads and sets its scene fields (both Gent parameters for `gent`), knows
    its interval and continues the moduli in their logarithm; setting the load stepped along the path, or `gent`
    where G^d and G^e differ, is refused."""
    from reproduction.boundaries import parameters

    scene = coated()
    for name, value in (("te", 0.95), ("td", 0.8), ("mu_ratio", 3.0), ("P", 0.05), ("gent", 50.0)):
        lens = parameters.parameter(name)
        moved = lens.set(scene, value)
        assert lens.get(moved) == value and trace.parameter_value(moved, name) == value
        assert lens.value(lens.coordinate(value)) == pytest.approx(value, rel=1e-15)
        assert lens.coordinate(value) == pytest.approx(np.log(value) if name in trace.LOG_SCALED else value)
    assert (moved.material.Gd, moved.material.Ge) == (50.0, 50.0)
    assert trace.parameter_bounds("te") == (0.0, 1.0) and parameters.parameter("mu_ratio").log
    assert set(trace.PARAMETERS) | {"gent"} == set(trace.SENSITIVITY_PARAMETERS)
    with pytest.raises(InputError, match="stepped along this path"):
        parameters.parameter("V").set(scene, 0.1)
    with pytest.raises(InputError, match="differ in this scene"):
        parameters.parameter("gent").get(scene.replace(material={"Gd": 50.0, "Ge": 60.0}))
    with pytest.raises(InputError, match="must be positive"):
        parameters.parameter("mu_ratio").coordinate(0.0)


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="unknown parameter"):
        trace.Family(elastic(), "compression", "thickness")
    with pytest.raises(InputError, match="stepped along this path"):
        trace.Family(coated(), "extension", "V")
    with pytest.raises(InputError, match="only inflates"):
        trace.Family(coated(), "compression", "te")
    with pytest.raises(InputError, match="two different ends"):
        trace.marginal(elastic(), "compression", "te", 0.5, 0.5)
    with pytest.raises(InputError, match="radius ratio"):
        trace.marginal(elastic(), "compression", "te", 0.5, 1.2)
    with pytest.raises(InputError, match="bifurcates on the path at both"):
        trace.locate_turn(trace.Family(coated(electrical="grounded-interface"), "extension", "te"), 1, 0.9, 0.99)


def test_cli_trace(capsys):
    """`python -m reproduction trace ... --over te=0.4:0.5 --json`: the envelope, the located switch 9 -> 2 and the
    (empty: a compression path has no limit point) folds; bad input exits with 2 and one line."""
    import json

    from reproduction.cli import main

    assert main(["trace", "--td", "1", "--te", "0.5", "--V", "0", "--side", "compression", "--over", "te=0.4:0.5",
                 "--modes", "2,9", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"envelope", "switches", "folds", "turns", "curves"} <= set(out)
    assert [(s["from"], s["to"]) for s in out["switches"]] == [(9, 2)]
    assert out["switches"][0]["te"] == pytest.approx(0.442901, abs=2e-6) and out["folds"] == []
    assert {"te", "m", "lambda_i", "P", "V"} == set(out["envelope"][0])
    for bad in (["--over", "thickness=0.4:0.5"], ["--over", "te=0.4"], ["--over", "te=0.4:1.5"]):
        assert main(["trace", "--td", "1", "--te", "0.5", "--V", "0", "--modes", "2", *bad]) == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["trace", "--td", "0.9", "--te", "0.95", "--P", "0", "--modes", "1", "--over", "V=0:0.3"]) == 2
    assert "stepped along this path" in capsys.readouterr().err
