"""The trace and design asks (reproduction/pipeline/boundary_asks.py): the example scenes give the switches and the
value of the `trace` and `design` commands, and a second run reads them from the store; the [trace] and [design]
tables validate themselves."""

import json
from pathlib import Path

import pytest

from reproduction import paper, pipeline
from reproduction.cli import main
from reproduction.errors import InputError
from reproduction.scene import DesignSettings, Scene, TraceSettings
from reproduction.store import Store

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def cli(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def twice(tmp_path, scene, ask):
    """The answer of `ask` computed into a fresh store, and read back from it by a second run (no computation)."""
    first = pipeline.run(scene, Store(tmp_path), quiet=True)[ask]
    again = Store(tmp_path)
    second = pipeline.run(scene, again, quiet=True)[ask]
    assert again.misses == 0 and again.hits >= 1 and second == first
    return first


def test_trace_scene_gives_the_trace_commands_switches_from_the_store(tmp_path, capsys):
    """examples/traced_elastic_monolayer.toml (t^d = 1, V̄ = 0, compression, t^e 0.3 -> 0.95, modes 1-11) against
    `trace --td 1 --te 0.3 --V 0 --over te=0.3:0.95 --modes 1-11`: the same switches (parameter's value, from, to)
    to the last digit, the plateau edge 9 -> 2 first (Fig. 4); a second run reads the curves from the store."""
    scene = Scene.load(str(EXAMPLES / "traced_elastic_monolayer.toml"))
    answer = twice(tmp_path, scene, "trace")
    command = cli(capsys, "trace", "--td", "1", "--te", "0.3", "--V", "0", "--side", "compression",
                  "--over", "te=0.3:0.95", "--modes", "1-11")
    assert answer["switches"] == command["switches"] and answer["envelope"] == command["envelope"]
    assert [(s["from"], s["to"]) for s in answer["switches"]][:2] == [(9, 2), (2, 3)]
    assert answer["switches"][0]["te"] == pytest.approx(0.442901, abs=2e-6)
    assert {"te", "from", "to", "lambda_i"} <= set(answer["switches"][0])
    assert command["folds"] == [] and answer["folds"]["curves"] == []        # no limit point in compression
    assert {c["m"] for c in answer["curves"]} == set(range(2, 12))          # m = 1 never bifurcates
    assert (answer["parameter"], answer["range"], answer["side"]) == ("te", [0.3, 0.95], "compression")


def test_design_scene_gives_the_design_commands_value_from_the_store(tmp_path, capsys):
    """examples/design_critical_coating.toml (suppress necking by varying t^e, t^d = 0.9, P̄ = 0, passive coating)
    against `design --suppress necking --vary te --td 0.9 --te 0.95 --P 0 --electrical passive-coating`: the same
    value (Fig. 7's t^e_c = 0.976 at μ^e = μ^d), mode and sensitivities; `--vary te` needs no `--te` (the search
    starts from the middle of the range) and finds the same boundary to 1e-9; a second run reads the store."""
    scene = Scene.load(str(EXAMPLES / "design_critical_coating.toml"))
    answer = twice(tmp_path, scene, "design")
    flags = ["design", "--suppress", "necking", "--vary", "te", "--td", "0.9", "--P", "0", "--mu-ratio", "1",
             "--electrical", "passive-coating"]
    command = cli(capsys, *flags, "--te", "0.95")
    assert answer == command
    assert (answer["value"], answer["mode"]) == (pytest.approx(0.97540479, abs=1e-7), 1)
    assert set(answer["sensitivities"]) == {"td", "mu_ratio", "P", "gent"}
    started_elsewhere = cli(capsys, *flags)
    assert started_elsewhere["value"] == pytest.approx(answer["value"], abs=1e-9)
    assert main(["design", "--suppress", "necking", "--vary", "te", "--te", "0.95", "--P", "0"]) == 2
    assert "--td is needed" in capsys.readouterr().err


def test_each_traced_curve_is_one_store_item_keyed_on_what_it_reads(tmp_path):
    """A curve is read back unchanged; the scene's name is not part of its key, its range is; a damaged item is
    computed again."""
    scene = paper.voltage_controlled_bilayer(0.95, 0.0, "passive-coating").replace(
        asks=("trace",), trace=TraceSettings(over="te=0.85:0.99", curves=("folds",)))
    store = Store(tmp_path)
    answers = pipeline.run(scene, store, quiet=True)
    first = answers["trace"]
    assert (store.misses, store.hits) == (1, 0) and first["folds"]["curves"]
    assert answers["physics"]["solvers"] == ["radial", "impedance", "roots continued in a parameter"]
    other = Store(tmp_path)
    pipeline.run(scene.replace(name="renamed"), other, quiet=True)
    pipeline.run(scene.replace(trace={"over": "te=0.85:0.98"}), other, quiet=True)
    assert (other.hits, other.misses) == (1, 1)
    for item in (tmp_path / "trace").glob("*.json"):
        item.write_text(item.read_text()[:-20])
    again = Store(tmp_path)
    assert pipeline.run(scene, again, quiet=True)["trace"] == first and again.misses == 1


def test_the_figures_traces_are_scenes_that_ask_trace():
    """Figs. 4, 6, 7 read scenes of the registry that ask "trace": Fig. 7's is the turn of m = 1 in t^e traced along
    μ^e/μ^d; every one survives a TOML round trip (so `run` can repeat it)."""
    for figure in ("fig04", "fig06", "fig07"):
        for scene in paper.traces(figure).values():
            assert scene.asks == ("trace",)
            assert Scene.from_toml(scene.to_toml()) == scene
    fig7 = paper.traces("fig07")[0.0].trace
    assert (fig7.curves, fig7.span[0], fig7.along_span[0], fig7.mode) == (("turn",), "te", "mu_ratio", 1)


@pytest.mark.parametrize("make, words", [
    (lambda s: s.replace(asks=("trace",)), "needs \\[trace\\] over"),
    (lambda s: s.replace(asks=("design",)), "needs \\[design\\] suppress"),
    (lambda s: s.replace(asks=("trace",), trace=TraceSettings(over="V=0:0.3")), "stepped along this path"),
    (lambda s: s.replace(asks=("trace",), trace=TraceSettings(over="te=0.9:0.99", side="compression")),
     "has the side"),
    (lambda s: TraceSettings(over="thickness=0.4:0.5"), "unknown parameter"),
    (lambda s: TraceSettings(over="te=0.4"), "NAME=A:B"),
    (lambda s: TraceSettings(over="te=0.4:0.4"), "two different ends"),
    (lambda s: TraceSettings(over="te=0.4:0.5", curves=("turn",)), "along"),
    (lambda s: TraceSettings(over="te=0.4:0.5", curves=("envelope",)), "unknown \\[trace\\] curve"),
    (lambda s: TraceSettings(over="te=0.4:0.5", checks=1), ">= 2"),
    (lambda s: DesignSettings(suppress="creasing", vary="te"), "unknown \\[design\\] instability"),
    (lambda s: DesignSettings(suppress="necking", vary="V"), "unknown parameter"),
    (lambda s: DesignSettings(suppress="necking", vary="te", range=(0.99, 0.9)), "min < max"),
])
def test_bad_trace_and_design_tables_are_refused(make, words):
    scene = paper.voltage_controlled_bilayer(0.95, 0.0, "passive-coating")
    with pytest.raises(InputError, match=words):
        make(scene)


def test_a_range_outside_the_parameter_is_refused_before_any_work():
    with pytest.raises(InputError, match=r"\[trace\] over: te = 1.5 is outside \[0.001, 1\]"):
        scene = paper.elastic_monolayer(0.5).replace(asks=("trace",), trace=TraceSettings(over="te=0.4:1.5"))
        pipeline.run(scene, quiet=True)
