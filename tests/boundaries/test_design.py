"""Design by root-finding (reproduction.boundaries.design): the boundary values against the claims' critical coating and
an independent search, and the implicit-function sensitivities against finite differences of re-solved designs."""

import numpy as np
import pytest

from reproduction.boundaries import codim2, design
from reproduction.errors import InputError
from reproduction.physics import stability
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings


def coated(te=0.99, electrical="passive-coating", td=0.9, P=0.0):
    return Scene(Geometry(td, te), Material(mu_ratio=1.0), Loading(control="V", P=P, side="extension"),
                 asks=("stability",), stability=StabilitySettings(modes=(1,), electrical=electrical))


def elastic(te=0.8, P=-0.5):
    return Scene(Geometry(1.0, te), Material(), Loading(control="P", V=0.0, P=P, side="compression"),
                 asks=("stability",), stability=StabilitySettings(modes=tuple(range(2, 12))))


@pytest.fixture(scope="module")
def necking():
    return design.design(coated(), "necking", "te")


def test_thinnest_coating_that_suppresses_necking_is_the_claims_critical_coating(necking):
    """Fig. 7 (passive coating, μ^e = μ^d, P̄ = 0): the thickest t^e without necking is the paper's t^e_c = 0.976
    (claim fig7-critical-te, to its three digits), equal to the critical coating of `codim2` to 1e-8; the
    boundary is a turn (the two m = 1 roots meeting), necking occurs above it."""
    assert necking["value"] == pytest.approx(0.976, abs=1e-3)
    assert necking["value"] == pytest.approx(codim2.critical_coating(0.9, 1.0, 0.0, "passive-coating", xtol=1e-9),
                                             abs=1e-8)
    assert (necking["mode"], necking["system"], necking["suppressed_when"][:4]) == (1, "turn", "te <")
    assert set(necking["sensitivities"]) == {"td", "mu_ratio", "P", "gent"}


def test_a_far_start_reaches_the_same_boundary(necking):
    """From t^e = 0.5 (no necking there) the steps grow past t^e = 1; the one beyond it looks at the DE monolayer
    t^e = 1 (necking) and the bracket between closes on the same t^e_c, to 1e-9."""
    assert design.design(coated(te=0.5), "necking", "te")["value"] == pytest.approx(necking["value"], abs=1e-9)


def test_necking_sensitivities_match_finite_differences(necking):
    """d t^e_c / d t^d and d λ_i / d t^d from the implicit function theorem against central differences of the
    design re-solved at t^d ± 2e-3: to 2e-3 (measured 1e-4 and 4e-5; the differences' truncation error is of that
    order)."""
    h = 2e-3
    up, down = (design.design(coated(td=0.9 + s * h), "necking", "te") for s in (1.0, -1.0))
    fd_value = (up["value"] - down["value"]) / (2 * h)
    fd_lambda = (up["lambda_i"] - down["lambda_i"]) / (2 * h)
    sens = necking["sensitivities"]["td"]
    assert sens["value"] == pytest.approx(fd_value, rel=2e-3)
    assert sens["lambda_i"] == pytest.approx(fd_lambda, rel=2e-3)


def test_buckling_at_an_operating_pressure():
    """The elastic monolayer loaded to P̄ = -0.5: the thickest wall ratio t^e (thinnest wall) that does not buckle
    before that pressure.  A fresh search at the boundary puts the threshold at P̄ = -0.5 to 1e-8, in the mode
    reported; thinner walls buckle earlier.  The sensitivity to the operating load matches a central difference
    of re-solved designs (P̄ ± 0.01) to 1%."""
    out = design.design(elastic(), "buckling", "te")
    assert out["system"] == "load" and out["operating_load"] == -0.5
    path = stability.loading_path(Geometry(1.0, out["value"]), Material(), "P", 0.0, "compression")
    roots = stability.first_root_table([path], range(2, 12))[0]
    k = int(np.nanargmax(roots))
    assert k + 2 == out["mode"] and roots[k] == pytest.approx(out["lambda_i"], abs=1e-8)
    assert float(path.loads(np.array([roots[k]]))[0][0]) == pytest.approx(-0.5, abs=1e-8)
    assert out["suppressed_when"].startswith("te <")
    h = 0.01
    up, down = (design.design(elastic(P=-0.5 + s * h), "buckling", "te")["value"] for s in (1.0, -1.0))
    assert out["sensitivities"]["operating_load"]["value"] == pytest.approx((up - down) / (2 * h), rel=0.01)


def test_bad_designs_are_refused():
    with pytest.raises(InputError, match="unknown instability"):
        design.design(coated(), "creasing", "te")
    with pytest.raises(InputError, match="--vary"):
        design.design(coated(), "necking", "V")
    with pytest.raises(InputError, match="voltage-controlled path only inflates"):
        design.design(coated(), "buckling", "te")
    # the grounded-interface reading necks for every coating (docs/incremental.md): no boundary
    with pytest.raises(InputError, match="no boundary"):
        design.design(coated(te=0.95, electrical="grounded-interface"), "necking", "te", bounds=(0.9, 1.0))


def test_cli_design(capsys):
    """`python -m reproduction design --suppress necking --vary te ... --json` answers {vary, value, mode,
    sensitivities}; bad input exits with 2 and one line."""
    import json

    from reproduction.cli import main

    assert main(["design", "--suppress", "necking", "--vary", "te", "--td", "0.9", "--te", "0.99", "--mu-ratio", "1",
                 "--P", "0", "--electrical", "passive-coating", "--modes", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"vary", "value", "mode", "sensitivities"} <= set(out)
    assert (out["vary"], out["mode"]) == ("te", 1) and out["value"] == pytest.approx(0.97540479, abs=1e-7)
    assert main(["design", "--suppress", "necking", "--vary", "te", "--td", "0.9", "--te", "0.99", "--P", "0",
                 "--side", "extension"]) == 2
    assert "side follows" in capsys.readouterr().err
    assert main(["design", "--suppress", "buckling", "--vary", "te", "--td", "0.9", "--te", "0.99", "--P", "0"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
