"""Bifurcation detection by finite elements and SLEPc (Section 5.2), checked against the impedance method.

The detection reads nothing from the impedance solver; the tests compare the two afterwards: the same critical
mode and P̄_c within 1% on the coarse mesh, for V̄ = 0.3, t^d = 0.9, mu^e/mu^d = 10.  The detection runs on the
project's continuation (pseudo-arclength in the stepped load, the eigenvalues of each Legendre mode as test
functions located on the path); the bifurcations are listed in the order met along the path.
"""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction.errors import ConvergenceError, InputError  # noqa: E402
from reproduction.fem.axisymmetric.detect import LOCATE_TOL, detect  # noqa: E402
from reproduction.physics import radial, stability  # noqa: E402
from reproduction.scene import FemSettings, Geometry, Loading, Material, Scene  # noqa: E402

MAT = Material(mu_ratio=10.0)
CASES = [(0.9, "compression"), (0.95, "compression"), (1.0, "compression"), (1.0, "extension")]
QUIET = lambda msg: None  # noqa: E731


def scene_of(te, V=0.3, control="P", td=0.9, material=MAT, **fem) -> Scene:
    loading = Loading(control=control, V=V) if control == "P" else Loading(control="V", P=0.0, side="extension")
    return Scene(Geometry(td, te), material, loading, asks=("fem",), fem=FemSettings(**fem))


def impedance_threshold(g, side, control="P", fixed=0.3, material=MAT):
    path = stability.loading_path(g, material, control, fixed, side)
    return stability.first_reached(stability.critical_points(path, range(1, 13)), path)


@pytest.fixture(scope="module")
def detected():
    return {case: detect(scene_of(case[0]), case[1], log=QUIET) for case in CASES}


@pytest.mark.parametrize("case", CASES, ids=[f"te={te}-{side}" for te, side in CASES])
def test_same_mode_and_threshold_as_the_impedance_method(detected, case):
    te, side = case
    out = detected[case]
    assert out["status"] == "bifurcation found"
    fe = out["first"]
    assert fe == out["bifurcations"][0]
    ref = impedance_threshold(Geometry(0.9, te), side)
    assert fe["m"] == ref.m
    assert fe["P"] == pytest.approx(ref.P, rel=1e-2)
    assert fe["purity"] > 0.9
    # the fundamental branch stayed spherical up to there: the branch's inner stretch is the radial one
    assert fe["lambda_i"] == pytest.approx(ref.lambda_i, abs=5e-3)
    # odd modes bifurcate exactly on the mirror-symmetric mesh; the even m = 4 of t^e = 0.9 is imperfect (the
    # discretisation's even-m content): the path bends round it, its eigenvalue dipping without a sign change
    assert fe["imperfect"] == (ref.m % 2 == 0)
    if fe["imperfect"]:
        assert fe["located_as"] == "near miss" and 0 < fe["eigenvalue_gap"] < 0.2
    else:
        assert fe["located_as"] == "crossing" and fe["tolerance"] == LOCATE_TOL and fe["eigenvalue_gap"] < 1e-6


def test_extension_passes_the_snap_through_fold(detected):
    out = detected[(1.0, "extension")]
    (fold,) = out["folds"]
    (limit, *_) = radial.pressure_limit_points(0.3, Geometry(0.9, 1.0), MAT)
    assert fold["P"] == pytest.approx(limit.P, rel=2e-3)
    assert fold["lambda_i"] == pytest.approx(limit.lambda_i, abs=1e-3)
    assert fold["dload_sign_change"]  # the path turns in P̄ there: a limit point, not a bifurcation
    # the necking bifurcation lies beyond it, on the descending part of the path
    neck = out["first"]
    assert neck["lambda_i"] > fold["lambda_i"] and neck["P"] < fold["P"]
    assert neck["m"] == 1 and not neck["path_turns"]
    # the points say where the path is stable: none unstable before the fold, one (the radial mode) after it
    before = [p for p in out["points"] if p["lambda_bar"] < fold["lambda_i"]]
    after = [p for p in out["points"] if fold["lambda_i"] < p["lambda_bar"] < neck["lambda_i"]]
    assert all(p["n_unstable"] == 0 for p in before) and after and all(p["n_unstable"] == 1 for p in after)


#: Section 5.3: "for t^e = 0.9 the bifurcation becomes transcritical", "for t^e = 0.95, 1 ... a subcritical
#: pitchfork"; in extension "a pitchfork bifurcation" (its branch goes on to lower P̄, the way the path goes).
KINDS = {(0.9, "compression"): "transcritical", (0.95, "compression"): "pitchfork-subcritical",
         (1.0, "compression"): "pitchfork-subcritical", (1.0, "extension"): "pitchfork-supercritical"}


@pytest.mark.parametrize("case", CASES, ids=[f"te={te}-{side}" for te, side in CASES])
def test_normal_form_names_the_kind_of_each_bifurcation(detected, case):
    """Koiter's coefficients from the FE energy along the null vector phi: the cubic a3 vanishes for the odd
    modes (the mesh's mirror symmetry) and not for the even one; the quartic b4 with its second-order correction
    decides sub- against supercritical.  Checked on themselves: phi is null (crossings), the second-order field
    solves K v_2 = -g/2, and c2 / phi^T M phi is the slope dmu/dP̄ of the mode's eigenvalue along the detected path
    at the crossing (a parabola through the last four points of the path, 1%)."""
    out = detected[case]
    fe = out["first"]
    form = fe["normal_form"]
    assert fe["kind"] == form["kind"] == KINDS[case]
    assert form["second_order_residual"] < 1e-4
    odd = fe["m"] % 2 == 1
    assert (abs(form["a3"]) < 1e-6 * abs(form["b4"])) == odd
    if odd:  # an exact crossing: phi is the null vector
        assert abs(form["eigenvalue"]) < 1e-6
    if odd and case[1] == "compression":  # the eigenvalue crosses with the slope c2 (in extension the path's
        # points beyond the snap-through fold are too far apart for a difference quotient of 1%)
        last = [p for p in out["points"] if str(fe["m"]) in p["eigenvalues"]][-4:]
        parabola = np.polyfit([p["P"] for p in last], [p["eigenvalues"][str(fe["m"])] for p in last], 2)
        assert form["c2"] / form["phi_M_phi"] == pytest.approx(np.polyval(np.polyder(parabola), fe["P"]), rel=1e-2)
    if not odd:  # the near miss of the imperfect even mode: phi is the nearly null mode there
        assert 0 < form["eigenvalue"] == pytest.approx(fe["eigenvalue_gap"], rel=1e-6)


def test_crossing_is_located_to_1e_8_in_pressure(detected):
    """Other steps (a short fixed one) bracket the crossing otherwise; the located P̄_c moves by less than 1e-8."""
    coarse = detected[(1.0, "compression")]
    fine = detect(scene_of(1.0, ds=0.004, ds_max=0.004), "compression", log=QUIET)
    assert len(fine["points"]) > 2 * len(coarse["points"])
    assert abs(fine["first"]["P"] - coarse["first"]["P"]) < 1e-8


def test_bifurcations_are_listed_in_the_order_met_along_the_path():
    """t^e = 0.999: m = 5 crosses at lambda_i = 0.97088, before m = 4 (an imperfect even mode) at 0.96932 on the
    compression path; the impedance method agrees that m = 5 comes first."""
    out = detect(scene_of(0.999, max_bifurcations=2), "compression", log=QUIET)
    first, second = out["bifurcations"]
    assert out["first"] == first
    assert (first["m"], second["m"]) == (5, 4)
    assert first["lambda_i"] == pytest.approx(0.97088, abs=1e-4) and second["lambda_i"] == pytest.approx(0.96932,
                                                                                                        abs=1e-4)
    assert first["lambda_i"] > second["lambda_i"]  # met first along a path of decreasing lambda_i
    ref = impedance_threshold(Geometry(0.9, 0.999), "compression")
    assert ref.m == 5 and first["P"] == pytest.approx(ref.P, rel=1e-3)


def test_a_stall_is_an_error_not_no_bifurcation(monkeypatch):
    """A path whose corrector stops converging before any bifurcation raises ConvergenceError saying where."""
    from reproduction.fem.axisymmetric.problem import BalloonProblem

    jacobian = BalloonProblem.jacobian

    def failing(self, x, p):
        if p < -0.02:  # the DE monolayer buckles at P̄ = -0.0473: make the corrector fail before it
            raise ConvergenceError("MUMPS failed (made to)")
        return jacobian(self, x, p)

    monkeypatch.setattr(BalloonProblem, "jacobian", failing)
    stalled = r"stalled at lambda_i = 0\.99\d*, P̄ = -0\.0\d*.*before any bifurcation"
    with pytest.raises(ConvergenceError, match=stalled):
        detect(scene_of(1.0, ds_min=1e-3), "compression", log=QUIET)


def test_the_coated_balloon_stays_spherical_in_extension():
    """t^e = 0.95 passes its snap-through fold with no bifurcation up to lambda_i = 1.9 (the monolayer necks at
    1.67), the coating stiffening every mode; the answer says so with the reason."""
    from reproduction.paper import coated_extension

    out = detect(coated_extension("coarse"), "extension", log=QUIET)
    assert out["bifurcations"] == [] and out["first"] is None
    assert out["status"].startswith("reached the end of the stretch range") and "1.9" in out["reason"]
    assert len(out["folds"]) == 1 and out["folds"][0]["dload_sign_change"]
    assert max(p["lambda_i_max"] - p["lambda_i_min"] for p in out["points"]) < 1e-3  # radially symmetric
    assert out["points"][-1]["lambda_bar"] >= 1.9


def test_voltage_controlled_path_at_fixed_pressure():
    """Control V at P̄ = 0: the voltage is the stepped load; the DE monolayer necks (m = 1) just before the
    voltage limit point, as the impedance method says."""
    g = Geometry(0.9, 1.0)
    out = detect(scene_of(1.0, control="V"), "extension", log=QUIET)
    fe = out["first"]
    ref = impedance_threshold(g, "extension", "V", 0.0)
    (limit, *_) = radial.voltage_limit_points(0.0, g, MAT)
    assert fe["m"] == ref.m == 1
    assert fe["V"] == pytest.approx(ref.V, rel=1e-3)
    assert fe["P"] == 0.0 and fe["lambda_i"] < limit.lambda_i
    assert out["fixed"] == {"P": 0.0}


def test_scene_settings_reach_the_detection(detected):
    out = detected[(1.0, "compression")]
    assert out["K"] == 1e3 and out["mesh"] == "coarse" and out["fixed"] == {"V": 0.3}
    assert out["geometry"] == {"td": 0.9, "te": 1.0} and out["dofs"] > 0
    stiffer = detect(scene_of(1.0, K=1e4), "compression", log=QUIET)
    assert stiffer["K"] == 1e4 and stiffer["first"]["m"] == 5
    assert stiffer["first"]["P"] != out["first"]["P"]  # the compressibility error moves the threshold
    with pytest.raises(InputError, match="3D"):
        detect(scene_of(1.0, model="3d"), "compression", log=QUIET)
    with pytest.raises(InputError, match="only inflates"):
        detect(scene_of(1.0, control="V"), "compression", log=QUIET)


@pytest.mark.slow  # 100 s: 13 202 DOFs and a thick wall's small steps near the threshold
def test_thick_elastic_balloon_reaches_its_m2_buckling():
    """t^d = 1, t^e = 0.5, V̄ = 0: the even m = 2 buckling at lambda_i = 0.7134 (impedance).  On the mesh it is
    imperfect: the path turns at a limit point where the m = 2 eigenvalue crosses zero, located to 1e-8."""
    material = Material()
    out = detect(scene_of(0.5, V=0.0, td=1.0, material=material), "compression", log=QUIET)
    fe = out["first"]
    ref = impedance_threshold(Geometry(1.0, 0.5), "compression", fixed=0.0, material=material)
    assert fe["m"] == ref.m == 2 and fe["imperfect"] and fe["path_turns"] and fe["located_as"] == "crossing"
    assert fe["lambda_i"] == pytest.approx(ref.lambda_i, abs=5e-3)
    assert fe["P"] == pytest.approx(ref.P, rel=2e-2)


def test_detect_command_line():
    cmd = [sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1", "--mu-ratio", "10",
           "--V", "0.3", "--mesh", "coarse", "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["first"]["m"] == 5 and data["dofs"] > 0 and data["seconds"] > 0
    assert data["first"]["P"] == pytest.approx(-0.047298, abs=1e-6)
    assert set(data["bifurcations"][0]) >= {"P", "V", "lambda_i", "m"}
    bad = subprocess.run(cmd[:-3] + ["--P", "0.1", "--json"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


@pytest.mark.mpi
@pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun")
def test_same_answer_under_mpirun_with_two_ranks(detected):
    cmd = ["mpirun", "-n", "2", sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1",
           "--mu-ratio", "10", "--V", "0.3", "--mesh", "coarse", "--json"]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    assert len(lines) == 1  # one answer, from rank 0
    data = json.loads(lines[0])
    serial = detected[(1.0, "compression")]
    assert data["ranks"] == 2 and data["dofs"] == serial["dofs"]
    assert data["first"]["m"] == serial["first"]["m"]
    assert data["first"]["P"] == pytest.approx(serial["first"]["P"], abs=1e-8)
