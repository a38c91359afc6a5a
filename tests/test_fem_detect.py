"""Bifurcation detection by finite elements and SLEPc (Section 5.2), checked against the impedance method.

The detection reads nothing from the impedance solver; the test compares the two afterwards: the same
critical mode and P̄_c within 1% on the coarse mesh, for V̄ = 0.3, t^d = 0.9, mu^e/mu^d = 10.
"""

import json
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction import radial, stability  # noqa: E402
from reproduction.fem.detect import DetectSettings, detect_bifurcations  # noqa: E402
from reproduction.scene import Geometry, Material  # noqa: E402

MAT = Material(mu_ratio=10.0)
CASES = [(0.9, "compression"), (0.95, "compression"), (1.0, "compression"), (1.0, "extension")]


def impedance_threshold(te, side):
    g = Geometry(0.9, te)
    path = stability.loading_path(g, MAT, "P", 0.3, side)
    return stability.marginal(stability.critical_points(path, range(1, 13)), path)


@pytest.fixture(scope="module")
def detected():
    return {case: detect_bifurcations(Geometry(0.9, case[0]), MAT, V=0.3, side=case[1], mesh="coarse",
                                      log=lambda msg: None) for case in CASES}


@pytest.mark.parametrize("case", CASES, ids=[f"te={te}-{side}" for te, side in CASES])
def test_same_mode_and_threshold_as_the_impedance_method(detected, case):
    te, side = case
    out = detected[case]
    assert out["status"] == "bifurcation found"
    fe = out["bifurcations"][0]
    ref = impedance_threshold(te, side)
    assert fe["m"] == ref.m
    assert fe["P"] == pytest.approx(ref.P, rel=1e-2)
    assert fe["purity"] > 0.9
    # the fundamental branch stayed spherical up to there: the branch's inner stretch is the radial one
    assert fe["lambda_i"] == pytest.approx(ref.lambda_i, abs=5e-3)


def test_extension_passes_the_snap_through_fold(detected):
    out = detected[(1.0, "extension")]
    (fold,) = out["folds"]
    (limit, *_) = radial.pressure_limit_points(0.3, Geometry(0.9, 1.0), MAT)
    assert fold["P"] == pytest.approx(limit.P, rel=2e-3)
    assert fold["lambda_i"] == pytest.approx(limit.lambda_i, abs=1e-3)
    assert fold["dload_sign_change"]  # dP̄/dlambda_i changes sign there: a limit point, not a bifurcation
    # the necking bifurcation lies beyond it, on the descending part of the path
    neck = out["bifurcations"][0]
    assert neck["lambda_i"] > fold["lambda_i"] and neck["P"] < fold["P"]
    assert neck["m"] == 1


def test_crossing_is_located_to_1e_4_in_pressure(detected):
    """Halving the sampling around the crossing moves the located P̄_c by less than 1e-4."""
    fine = detect_bifurcations(Geometry(0.9, 0.95), MAT, V=0.3, side="compression", mesh="coarse",
                               settings=DetectSettings(locate_spacing=2.5e-4, step=0.005, step_max=0.005), log=lambda m: None)
    assert abs(fine["bifurcations"][0]["P"] - detected[(0.95, "compression")]["bifurcations"][0]["P"]) < 1e-4


def test_detect_command_line():
    cmd = [sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1", "--mu-ratio", "10",
           "--V", "0.3", "--mesh", "coarse", "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["bifurcations"][0]["m"] == 5 and data["dofs"] > 0 and data["seconds"] > 0
    assert set(data["bifurcations"][0]) >= {"P", "V", "lambda_i", "m"}
    bad = subprocess.run(cmd[:-3] + ["--P", "0.1", "--json"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


@pytest.mark.mpi
@pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun")
def test_same_answer_under_mpirun_with_two_ranks(detected):
    cmd = ["mpirun", "-n", "2", sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1",
           "--mu-ratio", "10", "--V", "0.3", "--mesh", "coarse", "--json"]
    import os
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    assert len(lines) == 1  # one answer, from rank 0
    data = json.loads(lines[0])
    serial = detected[(1.0, "compression")]
    assert data["ranks"] == 2 and data["dofs"] == serial["dofs"]
    assert data["bifurcations"][0]["m"] == serial["bifurcations"][0]["m"]
    assert data["bifurcations"][0]["P"] == pytest.approx(serial["bifurcations"][0]["P"], abs=1e-9)


def test_voltage_controlled_path_at_fixed_pressure():
    """--P 0: the voltage is the unknown; the DE monolayer necks (m = 1) just before the voltage limit point,
    as the impedance method says."""
    g = Geometry(0.9, 1.0)
    out = detect_bifurcations(g, MAT, P=0.0, side="extension", mesh="coarse", log=lambda msg: None)
    fe = out["bifurcations"][0]
    path = stability.loading_path(g, MAT, "V", 0.0, "extension")
    ref = stability.marginal(stability.critical_points(path, range(1, 6)), path)
    (limit, *_) = radial.voltage_limit_points(0.0, g, MAT)
    assert fe["m"] == ref.m == 1
    assert fe["V"] == pytest.approx(ref.V, rel=1e-3)
    assert fe["P"] == 0.0 and fe["lambda_i"] < limit.lambda_i


def test_scene_settings_reach_the_detection(detected):
    from reproduction.fem.detect import detect_for_scene
    from reproduction.scene import FemSettings, Loading, Scene, StabilitySettings

    scene = Scene(Geometry(0.9, 1.0), MAT, Loading(control="P", V=0.3), asks=("fem",),
                  stability=StabilitySettings(side="compression"), fem=FemSettings(mesh="coarse", K=1e3))
    (out,) = detect_for_scene(scene, log=lambda msg: None)
    assert out["bifurcations"][0]["P"] == detected[(1.0, "compression")]["bifurcations"][0]["P"]
    assert out["K"] == 1e3 and out["mesh"] == "coarse"
