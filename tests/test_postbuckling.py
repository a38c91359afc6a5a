"""Post-buckling on the coarse mesh (Section 5.3): the statements of issue 6, computed.

V̄ = 0.3, t^d = 0.9, mu^e/mu^d = 10.  Imperfection delta A = +-1e-5 R_o along the finite-element critical mode
(the SLEPc eigenvector of the impedance method's critical m at its threshold); the impedance thresholds are
used only for comparison.  Where a branch leaves the fundamental one is `postbuckling.departure`: its limit
point if it turns, else the peak of its curvature; at the transcritical point Koiter's law, fitted to the
limit points of several delta A, gives the threshold without imperfection.
Branches are cut at A = 0.12 to keep the suite short (about 5 min on the 2 shared cores; the MPI comparison
is marked slow)."""

import json
import math
import os
import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")

from reproduction import continuation  # noqa: E402
from reproduction.fem import postbuckling as pb  # noqa: E402
from reproduction.fem.postbuckling import bifurcated, departure  # noqa: E402

pytestmark = pytest.mark.fem
A_STOP = 0.12


@pytest.fixture(scope="module")
def modes(tmp_path_factory):
    """Impedance thresholds and the FE critical eigenvectors, cached for the module."""
    folder = tmp_path_factory.mktemp("modes")
    cache = {}

    def get(te, side):
        if (te, side) not in cache:
            case = pb.Case(te=te, side=side, A_max=A_STOP)
            critical = pb.critical_mode(case)
            vector = pb.critical_eigenvector(case, critical, folder / f"{te}-{side}.npy")
            cache[te, side] = (case, critical, vector)
        return cache[te, side]

    return get


@pytest.fixture(scope="module")
def branches(modes):
    cache = {}

    def get(te, side, delta):
        if (te, side, delta) not in cache:
            case, critical, vector = modes(te, side)
            result, _ = pb.imperfect_run(case, delta, critical=critical, mode=vector, quiet=True)
            assert result.status == "stopped", result.status  # reached A_STOP
            cache[te, side, delta] = result
        return cache[te, side, delta]

    return get


@pytest.mark.parametrize("te", [0.95, 1.0])
def test_odd_mode_pitchfork_is_symmetric_and_subcritical(modes, branches, te):
    case, critical, _ = modes(te, "compression")
    assert critical["m"] == 5
    plus, minus = branches(te, "compression", 1e-5), branches(te, "compression", -1e-5)
    # symmetric under delta A -> -delta A: the same P̄(A) on both branches (the mesh is mirror symmetric and
    # P_5 is odd)
    A_p, P_p = bifurcated(plus)
    A_m, P_m = bifurcated(minus)
    grid = np.linspace(0.01, 0.1, 10)
    assert np.max(np.abs(np.interp(grid, A_p, P_p) - np.interp(grid, A_m, P_m))) < 5e-4
    for result in (plus, minus):
        P = result.branch.column("P")
        fold = result.branch.events("fold")
        assert fold, "the imperfect path of a subcritical pitchfork turns at a limit point"
        # leaves within 1% of the impedance threshold, then P̄ rises (less compression) as A grows
        assert departure(result) == pytest.approx(critical["P"], rel=1e-2)
        assert P[-1] > min(P) + 0.05 * abs(critical["P"])
        # unstable beyond the fold: an eigenvalue of the pressure-controlled tangent is negative
        after = result.branch.points.index(fold[0])
        assert all(pt.data["eig0"] < 0 for pt in result.branch.points[after + 1:])


def test_even_mode_bifurcation_is_transcritical(modes, branches):
    case, critical, vector = modes(0.9, "compression")
    assert critical["m"] % 2 == 0
    plus, minus = branches(0.9, "compression", 1e-5), branches(0.9, "compression", -1e-5)
    # the two branches differ: at the same amplitude the pressures differ by far more than the tolerance
    A_p, P_p = bifurcated(plus)
    A_m, P_m = bifurcated(minus)
    grid = np.linspace(0.02, 0.1, 9)
    assert np.min(np.abs(np.interp(grid, A_p, P_p) - np.interp(grid, A_m, P_m))) > 0.01
    # +delta A bends onto the bifurcated branch within 1% of the threshold
    assert departure(plus) == pytest.approx(critical["P"], rel=1e-2)
    # -delta A turns at once, at an imperfect limit point that moves like delta A^(1/2) (Koiter): fitted to
    # the limit points of five runs, the threshold of the model without imperfection matches the impedance one
    study = pb.limit_point_study(case, [-d for d in (3e-6, 5e-6, 1e-5, 2e-5, 4e-5)], "transcritical", critical,
                                 vector)
    fit = study["fit"]
    assert fit.residual < 1e-4
    assert fit.P_c == pytest.approx(critical["P"], rel=5e-3)
    # the limit points approach it as delta A falls; the perfect mesh's own imperfection in the mode (of the
    # other sign) is smaller than the paper's delta A, which therefore chooses the branch
    assert np.all(np.diff(np.abs(study["P_fold"])) < 0)
    assert 0 < fit.eps < 1e-5


def test_even_mode_protrudes_at_the_equator_or_closes_the_poles(modes):
    """Section 5.3 (Fig. 10): +delta A forms a protrusion along the equator; on -delta A the poles collapse until
    they touch (followed to a gap of 0.02 R_o: the model has no contact), with the pressure still compressive."""
    case, critical, vector = modes(0.9, "compression")
    shapes = pb.even_mode_shapes(case, critical, vector)
    assert shapes["bulge_theta_deg"] == pytest.approx(90.0, abs=3.0)
    assert shapes["status"] == "stopped" and shapes["pole_gap"] < case.pole_gap_min
    assert 0.5 < shapes["A_minus"] < 1.0 and shapes["P_minus"] < 0


def test_instability_report_finds_the_compressed_inner_face_of_the_fold(modes):
    """The report of the tangent (what `run_branch` records where a branch stops): on the +delta A branch of
    t^e = 0.9 the wall is most compressed on the inner face at the equator, the root of the protrusion, where the
    paper mesh stops (docs/postbuckling.md); the unloaded balloon's lowest mode is a global one."""
    case, critical, vector = modes(0.9, "compression")
    result, problem = pb.imperfect_run(replace(case, A_max=0.08), 1e-5, critical=critical, mode=vector, quiet=True)
    start = pb.instability_report(problem, result.branch.state(0), result.branch[0].p)
    assert not start["localised"] and start["eigenvalue"] > 0 and start["n_unstable"] == 0
    assert start["min_stretch"] > 0.98  # nearly unstrained at P̄ = 0
    end = pb.instability_report(problem, result.branch.state(-1), result.branch[-1].p)
    assert end["n_unstable"] >= 1 and end["eigenvalue"] < 0  # beyond the limit point
    assert end["min_stretch_R"] == pytest.approx(case.geometry.R_i, abs=0.01)  # on the inner face ...
    assert end["min_stretch_theta_deg"] == pytest.approx(90.0, abs=3.0)  # ... at the equator
    assert end["min_stretch"] < 0.8


def test_extension_necking_of_the_de_monolayer(modes, branches):
    case, critical, _ = modes(1.0, "extension")
    assert critical["m"] == 1
    result = branches(1.0, "extension", 1e-5)
    assert departure(result) == pytest.approx(critical["P"], rel=1e-2)
    # the path passed the snap-through fold of P̄ before necking
    assert result.branch.events("fold")[0].p > critical["P"]
    # progressive thinning: the thinnest point of the wall thins monotonically along the branch
    A = result.branch.column("A")
    ratio = result.branch.column("thickness_min") / result.branch.column("thickness_max")
    beyond = A > 1e-2
    assert np.all(np.diff(ratio[beyond]) < 0)
    assert ratio[-1] < 0.85


def test_coated_balloon_does_not_neck():
    """In extension only t^e = 1 necks: t^e = 0.95 passes its snap-through fold with no bifurcation up to the
    stretch at which the monolayer necks (lambda_i = 1.67), the coating stiffening every mode."""
    path = pb.symmetric_path(pb.Case(te=0.95, side="extension", P_range=(0.0, 2.0)), lambda_max=1.9)
    assert path["bifurcations"] == 0
    assert path["A_max"] < 1e-3  # still radially symmetric
    assert path["result"].branch.events("fold")  # it passed the snap-through fold


def test_large_steps_jump_over_the_turning_point_unless_safeguarded(modes):
    """The known trap (issue 6): the DE monolayer in compression with the authors' settings (secant predictor,
    fixed ds = 0.01, no other step control) passes the threshold and stays on the fundamental path; the
    safeguarded step control follows the subcritical branch through its turning point."""
    case, critical, vector = modes(1.0, "compression")
    bare = pb.default_settings(case, ds=0.01, ds_max=0.01, growth=1.0, safeguards=False, max_steps=14)
    problem = pb.build_problem(case, (vector, 1e-5))
    jumped = continuation.pseudo_arclength(problem, pb.ramp_voltage(problem, case.V), 0.0, bare, quiet=True)
    P, A = jumped.branch.column("P"), jumped.branch.column("A")
    assert P[-1] < 2 * critical["P"]  # far past the threshold ...
    assert np.max(A) < 2e-3  # ... with no buckle: the bifurcated branch was never visited
    assert jumped.branch[-1].data["eig1"] < 0  # on an unstable path, silently

    safe = pb.default_settings(case, ds=0.01, ds_max=0.01, max_steps=60)
    problem = pb.build_problem(case, (vector, 1e-5))
    followed = continuation.pseudo_arclength(problem, pb.ramp_voltage(problem, case.V), 0.0, safe,
                                             stop=lambda pt: pt.data["A"] > 0.05, quiet=True)
    assert followed.status == "stopped" and followed.rejected > 0
    (fold,) = followed.branch.events("fold")
    assert fold.p == pytest.approx(critical["P"], rel=1e-2)
    assert followed.branch[-1].p > fold.p


def test_switching_along_the_null_vector_matches_the_imperfect_branches(modes, branches):
    """Beyond the paper: on the perfect mesh the m = 5 crossing of the DE monolayer is an exact pitchfork; the
    branches followed from it along +-phi coincide with the imperfect branches away from the threshold."""
    case, critical, _ = modes(1.0, "compression")
    fundamental, problem = pb.fundamental_run(case, quiet=True)
    out = pb.switch_run(case, fundamental, problem, quiet=True)
    assert out["m"] == 5
    assert out["P_c"] == pytest.approx(critical["P"], rel=1e-2)
    imperfect = bifurcated(branches(1.0, "compression", 1e-5))
    grid = np.linspace(0.05, 0.1, 6)
    for sign, result in out["branches"].items():
        A, P = bifurcated(result)
        assert np.max(np.abs(np.interp(grid, A, P) - np.interp(grid, *imperfect))) < 2e-3
        assert math.copysign(1, result.branch[-1].data["A_signed"]) == sign


MPI_SCRIPT = """
import json
from mpi4py import MPI
from reproduction import continuation
from reproduction.fem import postbuckling as pb
case = pb.Case(te=1.0)
problem = pb.build_problem(case, (5, 1e-5))
x0 = pb.ramp_voltage(problem, case.V)
result = continuation.pseudo_arclength(problem, x0, 0.0, pb.default_settings(case, max_steps=8), quiet=True)
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps([[pt.p, pt.data["A"], pt.data["eig0"], pt.data["thickness_min"]] for pt in result.branch]))
"""


@pytest.mark.mpi
@pytest.mark.slow  # 40 s; the model's own MPI test (test_fem_detect) is in the default suite
@pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun")
def test_two_ranks_follow_the_same_branch():
    """The continuation's reductions go through the problem: two MPI ranks give the serial branch."""
    # os.environ is Python's copy, without what MPI_Init of this process set in the C environment (passing it
    # explicitly keeps the child mpirun from taking itself for a singleton of this process)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    run = lambda n: json.loads(subprocess.run(
        ["mpirun", "-n", str(n), sys.executable, "-c", MPI_SCRIPT], env=env,
        capture_output=True, text=True, check=True, timeout=600).stdout.strip().splitlines()[-1])
    serial, parallel = np.array(run(1)), np.array(run(2))
    assert serial.shape == parallel.shape
    assert np.allclose(serial, parallel, rtol=1e-6, atol=1e-9)


def test_impedance_mode_shape_and_fe_eigenvector_perturb_alike(modes, branches):
    """The paper perturbs the mesh by the linear analysis' mode (here `thresholds.mode_shape` of the impedance
    method); the FE critical eigenvector used elsewhere gives the same branch: the limit point of the DE
    monolayer in compression to 1e-4 and P̄(A) to 1e-3."""
    case, critical, _ = modes(1.0, "compression")
    paper_way, _ = pb.imperfect_run(case, 1e-5, critical=critical, mode="impedance", quiet=True)
    ours = branches(1.0, "compression", 1e-5)
    (fold_paper,), (fold_ours,) = paper_way.branch.events("fold"), ours.branch.events("fold")
    assert fold_paper.p == pytest.approx(fold_ours.p, abs=1e-4)
    grid = np.linspace(0.02, 0.1, 5)
    assert np.max(np.abs(np.interp(grid, *bifurcated(paper_way)) - np.interp(grid, *bifurcated(ours)))) < 1e-3
