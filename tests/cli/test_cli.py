"""The command line: JSON answers, exit code 2 and one line on bad input, no heavy imports."""

import json
import subprocess
import sys

import pytest

from reproduction.cli import main
from reproduction.physics import radial
from reproduction.scene import Geometry, Material


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_fundamental_from_stretch(capsys):
    code, out, _ = run(capsys, "fundamental", "--td", "0.9", "--te", "0.95", "--mu-ratio", "10", "--V", "0.3",
                       "--lambda-i", "1.2", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["P"] == pytest.approx(radial.pressure(1.2, 0.3, Geometry(0.9, 0.95), Material(mu_ratio=10)), rel=1e-12)
    assert {"lambda_i", "lambda_m", "lambda_o", "P", "V"} <= set(data)


def test_fundamental_with_both_loads_lists_solutions(capsys):
    code, out, _ = run(capsys, "fundamental", "--td", "0.9", "--te", "1", "--V", "0.3", "--P", "0.0", "--json")
    assert code == 0 and len(json.loads(out)["solutions"]) == 3


def test_snap_json(capsys):
    code, out, _ = run(capsys, "snap", "--td", "1", "--te", "0.7", "--V", "0", "--json")
    points = json.loads(out)["limit_points"]
    assert code == 0 and [p["kind"] for p in points] == ["maximum", "minimum"]
    code, out, _ = run(capsys, "snap", "--td", "0.9", "--te", "0.95", "--mu-ratio", "10", "--P", "0.06", "--json")
    assert json.loads(out)["control"] == "V" and json.loads(out)["limit_points"][0]["P"] == 0.06


@pytest.mark.parametrize("argv", [
    ["fundamental", "--td", "1.5", "--te", "0.9", "--V", "0", "--P", "0.1"],
    ["fundamental", "--td", "0.9", "--te", "0.9", "--mu-ratio", "-1", "--V", "0", "--P", "0.1"],
    ["fundamental", "--td", "0.9", "--te", "0.9", "--gent", "0", "--V", "0", "--P", "0.1"],
    ["snap", "--td", "0.9", "--te", "0.9", "--V", "0.1", "--unknown"],
    ["snap", "--td", "0.9", "--te", "0.9"],
    ["fundamental", "--td", "0.9", "--te", "1", "--V", "0.1", "--lambda-i", "9"],
    ["fundamental", "--td", "0.9", "--te", "0.95", "--V", "nan", "--lambda-i", "1.2"],
    ["fundamental", "--td", "0.9", "--te", "0.95", "--V", "inf", "--lambda-i", "1.2"],
    ["fundamental", "--td", "0.9", "--te", "0.95", "--mu-ratio", "1e308", "--V", "0.3", "--lambda-i", "1.2"],
    ["fundamental", "--td", "0.9", "--te", "0.95", "--gent=-inf", "--V", "0.3", "--lambda-i", "1.2"],
    ["snap", "--td", "0.9", "--te", "0.95", "--P", "nan"],
    ["critical", "--td", "0.9", "--te", "1", "--V", "0.3", "--modes", "1-100000000"],
    ["detect", "--td", "0.9", "--te", "1", "--V", "nan"],
    ["run", "no-such-scene.toml"],
    ["run", "examples/thick_elastic_balloon.toml", "--out", ""],
    ["postbuckling", "--te", "0.9", "--out", ""],
    ["which-branch", "--td", "0.9", "--te", "1", "--V", "0.3", "--imperfection", "0.5"],
    ["which-branch", "--td", "0.9", "--te", "1", "--V", "0.3", "--A-end", "-1"],
    ["which-branch", "--td", "0.9", "--te", "1", "--V", "0.3", "--seeds", "a,b"],
])
def test_bad_input_exits_2_with_one_line(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("error:")


def test_radial_commands_do_not_import_the_finite_element_stack():
    code = ("import sys, reproduction.cli as c; c.main(['snap','--td','0.9','--te','1','--V','0.1','--json']);"
            "heavy = [m for m in ('dolfinx', 'petsc4py', 'slepc4py', 'gmsh', 'ufl') if m in sys.modules];"
            "assert not heavy, heavy")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def test_the_radial_answers_keep_their_keys(capsys):
    """The commands are front-ends of the pipeline: their answers keep the keys they always had."""
    code, out, _ = run(capsys, "critical", "--td", "1", "--te", "0.9", "--V", "0", "--modes", "4-6", "--json")
    data = json.loads(out)
    assert code == 0 and {"control", "fixed", "side", "start", "end", "electrical", "modes", "critical",
                          "critical_is_largest_mode", "surface_limit"} <= set(data)
    assert data["critical"]["m"] == 5
    code, out, _ = run(capsys, "snap", "--td", "1", "--te", "0.9", "--V", "0", "--json")
    assert {"control", "limit_points", "snap"} <= set(json.loads(out))


def test_a_sweep_may_reach_a_monolayer(capsys):
    """t^e from 0.3 to 1 with t^d = 0.9: the last wall has no coating (another kind of wall, another batch)."""
    code, out, err = run(capsys, "marginal", "--td", "0.9", "--te", "0.3", "--V", "0", "--sweep", "te", "--to", "1",
                         "--count", "3", "--modes", "1-3", "--json")
    assert code == 0, err
    rows = json.loads(out)["thresholds"]
    assert [r["te"] for r in rows] == pytest.approx([0.3, 0.65, 1.0]) and all(r["m"] in (2, 3) for r in rows)
