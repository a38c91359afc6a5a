"""The figure beyond the paper made by a sweep (figures/beyond_sweep_coated.py), built through `python -m figures`
into a temporary folder: registered for `make figures`, its files, and its CSV against a direct computation of one
impedance point (`run` on the point's scene) and of one finite-element point (its detection), which also agrees
with the impedance threshold on the coarse mesh."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from reproduction import pipeline
from reproduction.paper.scenes import SWEEP_FE_MU, SWEEP_FE_TE, SWEEP_MU, SWEEP_TE, coated_sweep
from reproduction.scene import Scene
from reproduction.scene import sweep as scene_sweep
from reproduction.store import Store

ROOT = Path(__file__).resolve().parents[2]
NAME = "beyond_sweep_coated"


def test_the_figure_is_registered_for_make_figures():
    from figures.__main__ import names

    assert NAME in names()


def point(data: dict, te: float, mu: float) -> Scene:
    return Scene.from_dict(scene_sweep.with_values(data, {"geometry.te": te, "material.mu_ratio": mu}))


@pytest.mark.slow
def test_the_csv_is_the_pipeline_answer_of_its_points(tmp_path):
    env = dict(os.environ, REPRODUCTION_FIGURES_OUT=str(tmp_path), PYTHONPATH=str(ROOT))
    env.pop("REPRODUCTION_STORE", None)
    done = subprocess.run([sys.executable, "-m", "figures", NAME], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=1200)
    assert done.returncode == 0, done.stderr
    for ext in ("pdf", "png", "csv", "scenes.json"):
        assert (tmp_path / f"{NAME}.{ext}").stat().st_size > 0
    scenes = json.loads((tmp_path / f"{NAME}.scenes.json").read_text())
    assert len(scenes) == len(SWEEP_TE) * len(SWEEP_MU) + len(SWEEP_FE_TE)
    lines = (tmp_path / f"{NAME}.csv").read_text().splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    impedance = {(float(r["te"]), float(r["mu_ratio"])): r for r in rows if r["series"] == "impedance"}
    fem = {float(r["te"]): r for r in rows if r["series"] == "fem coarse"}
    assert len(impedance) == len(SWEEP_TE) * len(SWEEP_MU) and sorted(fem) == sorted(SWEEP_FE_TE)
    # one impedance point: `run` on its scene
    row = impedance[(0.95, 10.0)]
    critical = pipeline.run(point(coated_sweep(), 0.95, 10.0), Store(None), quiet=True)["stability"]["extension"]
    assert int(row["m"]) == critical["critical"]["m"]
    assert float(row["lambda_i"]) == pytest.approx(critical["critical"]["lambda_i"], rel=1e-10)
    # one finite-element point: its detection, and the impedance threshold of the same point beside it
    te = SWEEP_FE_TE[-1]
    detected = pipeline.run(point(coated_sweep(fem=True), te, SWEEP_FE_MU), Store(None), quiet=True)
    first = detected["fem"]["extension"]["bifurcations"][0]
    row = fem[te]
    assert int(row["m"]) == first["m"] and float(row["lambda_i"]) == pytest.approx(first["lambda_i"], rel=1e-10)
    same = impedance[(te, SWEEP_FE_MU)]
    assert row["impedance_m"] == same["m"] and row["impedance_lambda_i"] == same["lambda_i"]
    # the coarse mesh's necking point within 1e-3 of the impedance threshold (measured: 1.1e-4)
    assert int(row["m"]) == int(same["m"]) == 1
    assert float(row["lambda_i"]) == pytest.approx(float(same["lambda_i"]), rel=1e-3)
