"""Figures 3-8: one cheap figure end to end (its scenes, CSV and store), and the pieces the others share (mode
shapes, higher modes)."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reproduction.physics import modes, stability, thresholds
from reproduction.scene import Geometry, Material, Scene

ROOT = Path(__file__).resolve().parents[2]


def read_csv(path: Path):
    lines = path.read_text(encoding="utf-8").splitlines()
    parameters = {l[2:].split(" = ")[0]: json.loads(l.split(" = ", 1)[1]) for l in lines if l.startswith("# ")}
    rows = list(csv.DictReader(l for l in lines if not l.startswith("# ")))
    return parameters, rows


def test_fig03_end_to_end(tmp_path):
    """`python -m figures fig03` writes the pdf, png, CSV with its parameters and the scenes, into
    REPRODUCTION_FIGURES_OUT, and the CSV carries the thresholds of the three walls."""
    env = dict(os.environ, REPRODUCTION_FIGURES_OUT=str(tmp_path), PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", "figures", "fig03"], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    for ext in ("pdf", "png", "csv", "scenes.json"):
        assert (tmp_path / f"fig03.{ext}").stat().st_size > 0
    parameters, rows = read_csv(tmp_path / "fig03.csv")
    assert parameters["te"] == [0.4, 0.6, 0.9] and parameters["V"] == 0.0
    assert {"series", "te", "lambda_i", "P", "m", "outer_over_inner_U_r"} <= set(rows[0])
    buckling = {float(r["te"]): r for r in rows if r["series"] == "buckling"}
    assert {te: int(r["m"]) for te, r in buckling.items()} == {0.4: 9, 0.6: 2, 0.9: 5}
    assert float(buckling[0.4]["lambda_i"]) == pytest.approx(0.68422, abs=1e-5)   # the Fig. 4 plateau
    assert float(buckling[0.4]["outer_over_inner_U_r"]) < 0.01                     # wrinkles on the inner face
    assert all(float(r["P"]) < 0 for r in buckling.values())
    snaps = [r for r in rows if r["series"] == "snap-maximum"]
    assert len(snaps) == 3 and all(float(r["P"]) > 0 for r in snaps)
    scenes = [Scene.from_dict(d) for d in json.loads((tmp_path / "fig03.scenes.json").read_text())]
    assert [s.geometry.te for s in scenes] == [0.4, 0.6, 0.9]
    assert json.loads((tmp_path / "timings.json").read_text())["fig03"] > 0
    # the stability answers went to the store, one item per wall, and a rerun reads them back
    assert len(list((tmp_path / "store" / "stability").glob("*.json"))) == 3
    again = subprocess.run([sys.executable, "-m", "figures", "fig03"], cwd=ROOT, env=env, capture_output=True,
                           text=True, timeout=600)
    assert again.returncode == 0 and "stability" not in again.stderr    # nothing computed again
    assert read_csv(tmp_path / "fig03.csv")[1] == rows


def test_mode_shape_is_the_null_vector_and_decays_in_thick_walls():
    """The reconstructed shape satisfies the interface condition it came from, is normalised, and a thick wall's
    m = 9 wrinkle is confined to the inner face while a thin wall's m = 5 moves the whole wall."""
    thick = stability.loading_path(Geometry(1.0, 0.4), Material(), "P", 0.0, "compression")
    lam = stability.first_roots([thick], 9)[0]
    shape = modes.mode_shape(thick.states([lam]), 9)
    assert max(np.max(np.hypot(shape.U_r[k], shape.U_theta[k])) for k in shape.r) == pytest.approx(1.0)
    assert shape.surface_ratio() < 0.01
    assert shape.r["elastic"][0] == pytest.approx(shape.r_i) and shape.r["elastic"][-1] == pytest.approx(shape.r_o)
    thin = stability.loading_path(Geometry(1.0, 0.9), Material(), "P", 0.0, "compression")
    lam = stability.first_roots([thin], 5)[0]
    assert modes.mode_shape(thin.states([lam]), 5).surface_ratio() > 0.9


def test_bilayer_shape_is_continuous_at_the_interface():
    g, mat = Geometry(0.9, 0.9), Material(mu_ratio=10.0)
    path = stability.loading_path(g, mat, "P", 0.3, "compression")
    lam = stability.first_roots([path], 4)[0]
    for reading in ("grounded-interface", "passive-coating"):
        shape = modes.mode_shape(path.states([lam]), 4, reading)
        assert shape.r["de"][-1] == pytest.approx(shape.r["elastic"][0], rel=1e-12)
        assert shape.U_r["de"][-1] == pytest.approx(shape.U_r["elastic"][0], abs=1e-12)
        assert shape.U_theta["de"][-1] == pytest.approx(shape.U_theta["elastic"][0], abs=1e-12)


def test_higher_modes_come_first_only_where_they_do():
    """Thin elastic shell t^e = 0.99: a mode above 11 bifurcates before the paper's threshold (m = 17); at t^e = 0.9
    none does."""
    paths = [stability.loading_path(Geometry(1.0, te), Material(), "P", 0.0, "compression") for te in (0.9, 0.99)]
    found = thresholds.thresholds(paths, beyond=range(12, 25))
    paper, overall = found.in_modes, found.first
    assert overall[0] is paper[0] and paper[0].m == 5
    assert paper[1].m == 11 and overall[1].m == 17
    assert overall[1].lambda_i > paper[1].lambda_i      # reached first along the compression path from 1
    # the winner is refined to the solver's tolerance: it is the root of its own mode
    assert stability.first_roots([paths[1]], 17)[0] == pytest.approx(overall[1].lambda_i, abs=1e-9)


def test_necking_margin_changes_sign_at_the_critical_coating():
    """Passive-coating reading, μ^e = μ^d, P̄ = 0: necking (a positive m = 1 margin) for t^e = 0.99, none for 0.95."""
    assert thresholds.necking_margin(0.99, 0.9, 1.0, 0.0, "passive-coating") > 0
    assert thresholds.necking_margin(0.95, 0.9, 1.0, 0.0, "passive-coating") < 0
