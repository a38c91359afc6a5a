"""The viscoelastic figures (figures/viscous_ramps.py, viscous_creep.py, viscous_rate.py) built through their modules
into a temporary output folder: their files, CSV columns and one physical statement each; their example scenes."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reproduction import pipeline
from reproduction.paper.claims import viscoelastic as ve
from reproduction.scene import Scene
from reproduction.store import Store

ROOT = Path(__file__).resolve().parents[2]
NAMES = ("viscous_ramps", "viscous_creep", "viscous_rate")


def read_csv(path: Path):
    lines = path.read_text(encoding="utf-8").splitlines()
    parameters = {l[2:].split(" = ")[0]: json.loads(l.split(" = ", 1)[1]) for l in lines if l.startswith("# ")}
    return parameters, list(csv.DictReader(l for l in lines if not l.startswith("# ")))


@pytest.fixture(scope="module")
def out(tmp_path_factory, paper_store):
    """`python -m figures viscous_ramps viscous_creep viscous_rate` into a fresh folder, with the session's store of
    the paper's scenes (the claims read the same ramps: computed once)."""
    folder = tmp_path_factory.mktemp("viscous-figures")
    env = dict(os.environ, REPRODUCTION_FIGURES_OUT=str(folder), PYTHONPATH=str(ROOT),
               REPRODUCTION_STORE=str(paper_store.root))
    done = subprocess.run([sys.executable, "-m", "figures", *NAMES], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    return folder


def test_the_figures_are_registered_for_make_figures():
    from figures.__main__ import names

    assert set(NAMES) <= set(names())


def test_each_figure_writes_its_files_and_scenes(out):
    for name in NAMES:
        for ext in ("pdf", "png", "csv", "scenes.json"):
            assert (out / f"{name}.{ext}").stat().st_size > 0, f"{name}.{ext}"
    ramps = [Scene.from_dict(d) for d in json.loads((out / "viscous_ramps.scenes.json").read_text())]
    assert [s.loading.history[-1][0] for s in ramps] == pytest.approx([ve.V_TOP / r for r in ve.RAMP_RATES])
    assert len(json.loads((out / "viscous_rate.scenes.json").read_text())) == 2 * len(ve.SWEEP_RATES)


def test_ramps_lie_between_the_relaxed_and_instantaneous_elastic_curves(out):
    """Every state of the three ramps: V̄_relaxed(λ_i) <= V̄ <= V̄_instantaneous(λ_i) (to 1e-6: the branches carry
    a stress between none and the unrelaxed one), strictly inside away from λ_i = 1, and the slower the ramp the
    lower V̄ at the same stretch."""
    parameters, rows = read_csv(out / "viscous_ramps.csv")
    assert parameters["rates_per_tau"] == list(ve.RAMP_RATES) and parameters["P"] == 0.0
    assert {"series", "rate", "t", "lambda_i", "V", "dissipated"} <= set(rows[0])
    assert {r["series"] for r in rows} == {"ramp", "snap-through", "relaxed", "instantaneous"}
    curves = {}
    for rate in ve.RAMP_RATES:
        ramp = [r for r in rows if r["series"] == "ramp" and float(r["rate"]) == rate]
        lam, V = (np.array([float(r[k]) for r in ramp]) for k in ("lambda_i", "V"))
        lo, hi = ve.relaxed_voltage(lam), ve.instantaneous_voltage(lam)
        assert np.all(V >= lo - 1e-6) and np.all(V <= hi + 1e-6), rate
        inside = lam > 1.05
        assert np.all(V[inside] > lo[inside]) and np.all(V[inside] < hi[inside])
        curves[rate] = (lam, V)
    for fast, slow in zip(ve.RAMP_RATES, ve.RAMP_RATES[1:]):
        grid = np.linspace(1.05, 1.45, 9)
        assert np.all(np.interp(grid, *curves[slow]) < np.interp(grid, *curves[fast]))
    snaps = [float(r["V"]) for r in rows if r["series"] == "snap-through"]
    assert len(snaps) == 3


def test_the_marked_instability_time_is_the_history_answers_event_time(out, paper_store):
    """viscous_creep marks the first event of the history ask (read back from the figures' store): the same time to
    1e-9 s in its parameters and its event rows, and the CSV's series ends at it."""
    parameters, rows = read_csv(out / "viscous_creep.csv")
    assert {"series", "t", "lambda_i", "P", "V", "xi_inner_0", "xi_outer_0", "dissipated", "kind"} <= set(rows[0])
    answer = pipeline.run(ve.creep_scene(), Store(paper_store.root), quiet=True)["history"]
    first = ve.event(answer)
    assert first["kind"] == "snap-through"
    assert parameters["first_instability"]["t"] == pytest.approx(first["t"], abs=1e-9)
    events = [r for r in rows if r["series"] == "event"]
    assert float(events[0]["t"]) == pytest.approx(first["t"], abs=1e-9)
    times = [float(r["t"]) for r in rows if r["series"] == "history"]
    assert max(times) <= first["t"] + 1e-9 and 2.0 < first["t"] < 4.0


def test_rate_voltages_rise_between_their_elastic_limits(out):
    parameters, rows = read_csv(out / "viscous_rate.csv")
    assert parameters["rates_per_tau"] == list(ve.SWEEP_RATES) and parameters["breakdown"] == ve.BREAKDOWN
    assert {"series", "rate", "V", "lambda_i", "t"} <= set(rows[0])
    for kind in ("snap-through", "breakdown"):
        V = [float(r["V"]) for r in rows if r["series"] == kind]
        lo, hi = (float(next(r["V"] for r in rows if r["series"] == f"{kind}-{limit}"))
                  for limit in ("relaxed", "instantaneous"))
        assert len(V) == len(ve.SWEEP_RATES) and all(b > a for a, b in zip(V, V[1:])), kind
        assert lo < V[0] and V[-1] < hi, kind
    snap_lo = float(next(r["V"] for r in rows if r["series"] == "snap-through-relaxed"))
    assert snap_lo == pytest.approx(ve.snap_voltages()["relaxed"][1], abs=1e-12)


@pytest.mark.parametrize("name, scene", [("viscous_ramp", lambda: ve.ramp_scene(0.01)),
                                         ("viscous_rate", lambda: ve.ramp_scene(0.1, ve.BREAKDOWN)),
                                         ("viscous_creep", ve.creep_scene)])
def test_each_example_is_a_scene_of_its_figure(name, scene):
    assert Scene.load(str(ROOT / "examples" / f"{name}.toml")) == scene()
