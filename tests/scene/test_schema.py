"""The domains of the fields that range over another field's parameter (`[trace] over`, `along`, `at`,
`[design] range`) and of `[loading] history`, and docs/scenes.md stating the domain of every field."""

import dataclasses
import re
from pathlib import Path

import pytest

from reproduction.errors import InputError
from reproduction.scene import PARTS, DesignSettings, Loading, Scene, TraceSettings, schema
from reproduction.scene.viscous import ViscousSettings

DOCS = (Path(__file__).resolve().parents[2] / "docs" / "scenes.md").read_text(encoding="utf-8")
RADIUS = "outside [0.001, 1]: a radius ratio is at most 1"
MODULI = "outside [1e-06, 1e+06]: beyond it one layer is rigid or void"


@pytest.mark.parametrize("make, says", [
    (lambda: TraceSettings(over="te=0.3:2"), f"[trace] over: te = 2 is {RADIUS}"),
    (lambda: TraceSettings(over="td=0:0.9"), "[trace] over: td = 0 is outside [0.001, 1]: below, the radial"),
    (lambda: TraceSettings(over="mu_ratio=0.1:1e9"), f"[trace] over: mu_ratio = 1e+09 is {MODULI}"),
    (lambda: TraceSettings(over="V=-0.1:0.3"), "[trace] over: V = -0.1 is outside [0, 1e+06]: a magnitude"),
    (lambda: TraceSettings(over="P=-2e6:0"), "[trace] over: P = -2e+06 is outside [-1e+06, 1e+06]: beyond it the "
                                             "squared loads overflow"),
    (lambda: TraceSettings(over="te=0.3:0.9", at=(0.5, 1.5)), f"[trace] at: te = 1.5 is {RADIUS}"),
    (lambda: TraceSettings(over="te=0.9:0.99", curves=("turn",), along="mu_ratio=0.1:10", at=(1e7,)),
     f"[trace] at: mu_ratio = 1e+07 is {MODULI}"),
    (lambda: TraceSettings(over="te=0.9:0.99", curves=("turn",), along="mu_ratio=0:10"),
     f"[trace] along: mu_ratio = 0 is {MODULI}"),
    (lambda: DesignSettings(suppress="necking", vary="te", range=(2.0, 3.0)), f"[design] range: te = 2 is {RADIUS}"),
    (lambda: DesignSettings(suppress="buckling", vary="mu_ratio", range=(0.0, 10.0)),
     f"[design] range: mu_ratio = 0 is {MODULI}"),
    (lambda: Loading(control="P", history=((0.0, 0.0), (1.0, 1e308))),
     "[loading] history value = 1e+308 is outside [-1e+06, 1e+06]: beyond it the squared loads overflow"),
])
def test_values_beyond_their_parameters_domain_are_refused_with_one_line(make, says):
    with pytest.raises(InputError) as caught:
        make()
    message = str(caught.value)
    assert message.startswith(says) and "\n" not in message, message


def test_the_ends_of_the_parameters_domains_are_accepted():
    """The closed ends of each field's domain hold for the values ranging over it."""
    trace = TraceSettings(over="te=0.001:1", at=(0.001, 0.5, 1.0))
    assert trace.span == ("te", 0.001, 1.0) and trace.at == (0.001, 0.5, 1.0)
    turn = TraceSettings(over="te=0.9:0.99", curves=("turn",), along="mu_ratio=1e-6:1e6", at=(1e-6, 1e6))
    assert turn.along_span == ("mu_ratio", 1e-6, 1e6)
    assert TraceSettings(over="P=-1e6:1e6").span == ("P", -1e6, 1e6)
    assert TraceSettings(over="V=0:1e6").span == ("V", 0.0, 1e6)
    assert DesignSettings(suppress="necking", vary="td", range=(0.001, 1.0)).range == (0.001, 1.0)
    assert Loading(history=((0.0, -1e6), (1.0, 1e6))).history == ((0.0, -1e6), (1.0, 1e6))


def test_a_scene_file_is_held_to_the_same_domains():
    """`[trace] at` and `[design] range` read from TOML are refused as the constructors refuse them."""
    head = '[geometry]\ntd = 1\nte = 0.5\n'
    with pytest.raises(InputError, match=re.escape(f"[trace] at: te = 5 is {RADIUS}")):
        Scene.from_toml(head + '[trace]\nover = "te=0.4:0.6"\nat = [5.0]\n')
    with pytest.raises(InputError, match=re.escape(f"[design] range: te = 2 is {RADIUS}")):
        Scene.from_toml(head + '[design]\nsuppress = "buckling"\nvary = "te"\nrange = [2.0, 3.0]\n')
    scene = Scene.from_toml(head + '[trace]\nover = "te=0.4:0.6"\nat = [0.5]\n')
    assert scene.trace.at == (0.5,)


def _rows(section: str) -> dict[str, list[str]]:
    """{key: cells} of the table of docs/scenes.md section `section` (the heading "## `[section]`")."""
    text = DOCS.split(f"## `[{section}]`", 1)[1].split("\n## ", 1)[0]
    return {line.split("`")[1]: [c.strip() for c in line.strip("|").split("|")] for line in text.splitlines()
            if line.startswith("| `")}


def test_every_schema_field_has_its_domain_in_the_docs():
    """Each section's table names every field of the schema, with the schema's domain (a part's own fields are
    checked against its dataclass in tests/scene/test_scene.py)."""
    for section, fields in schema.SCHEMA.items():
        rows = _rows(section)
        assert set(rows) == set(fields), section
        for name in fields:
            assert rows[name][2] == schema.domain_text(section, name) != "", (section, name)
    assert set(schema.SCHEMA) == set(PARTS)


def test_the_viscous_table_and_the_sweep_state_their_domains():
    """`[material.viscous]` has a row per option with its domain; `[sweep]` states the domain of its values; the
    parameters' domains under `[trace]` are the schema's."""
    viscous = _rows("material.viscous")
    assert set(viscous) == {f.name for f in dataclasses.fields(ViscousSettings)}
    assert all(cells[2] for cells in viscous.values())
    (sweep,) = _rows("sweep").values()
    assert "each value in the field's domain" in sweep[2] and "100 000 points" in sweep[2]
    assert f"The parameters take the domains of their scene fields: {schema.parameter_domains_text()}." in DOCS


@pytest.mark.parametrize("options, says", [
    (dict(tol=0.5), "tol = 0.5 must be in (0, 0.1)"),
    (dict(quadrature=1), "quadrature = 1 must be an integer in [2, 200]"),
    (dict(modes=(0,)), "must be integers in 1..2000"),
    (dict(branches=({"mu": -1.0, "tau": 1.0},)), "mu = -1.0 must be >= 0"),
    (dict(branches=({"mu": 1.0, "tau": 0.0},)), "tau = 0.0 s must be positive"),
])
def test_the_viscous_domains_in_the_docs_are_the_ones_refused(options, says):
    """The [material.viscous] domains of docs/scenes.md, at their ends: refused just outside, accepted on them."""
    with pytest.raises(InputError, match=re.escape(says)):
        ViscousSettings(**options)
    edge = ViscousSettings(tol=0.099, quadrature=200, modes=(1, 2000), branches=({"mu": 0.0, "tau": 1e-9},))
    assert edge.quadrature == 200 and edge.branches == ((0.0, 1e-9),)
