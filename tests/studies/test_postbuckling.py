"""Post-buckling on the coarse mesh (Section 5.3): the statements of the paper, computed from the paper's scenes.

V̄ = 0.3, t^d = 0.9, mu^e/mu^d = 10.  Imperfection delta A = +-1e-5 R_o along the finite-element critical mode
(the SLEPc eigenvector of the impedance method's critical m at its threshold); the impedance thresholds are
used only for comparison.  Where a branch leaves the fundamental one is `analysis.departure`: its limit point if
it turns, else the peak of its curvature; at the transcritical point Koiter's law, fitted to the limit points of
several delta A, gives the threshold without imperfection.

All branches go through one results store for the module: each is computed once, to the furthest stop any test
asks, and read back cut at the others' stops (which is itself tested against fresh runs).  Branches are cut at
A = 0.12 to keep the suite short (about 5 min on the 2 shared cores; the MPI comparison is marked slow)."""

import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")

from reproduction import continuation, pipeline  # noqa: E402
from reproduction.errors import InputError  # noqa: E402
from reproduction.fem.axisymmetric import analysis  # noqa: E402
from reproduction.fem.axisymmetric.analysis import bifurcated, departure  # noqa: E402
from reproduction.fem.axisymmetric.problem import ramp  # noqa: E402
from reproduction.paper import KOITER_A_MAX, KOITER_DELTAS, postbuckling_scene  # noqa: E402
from reproduction.store import Store  # noqa: E402
from reproduction.studies import postbuckling as pb

pytestmark = pytest.mark.fem
A_STOP = 0.12
#: The one case whose branches are computed side by side (`postbuckling.compute_runs`' worker processes); the others
#: run in the test's process: under `make test` both cores already run tests, and a worker process only adds its
#: start-up (the libraries and the forms: about 2 s of CPU each on the coarse mesh).
SIDE_BY_SIDE = (1.0, "compression", "both")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return Store(tmp_path_factory.mktemp("store"))


@pytest.fixture(scope="module")
def runs(store):
    """runs(te, side, signs="both", at_fold=False, **postbuckling changes) -> (scene, critical, [BranchRun])."""
    def get(te, side="compression", signs="both", A_max=A_STOP, at_fold=False, **changes):
        workers = 2 if (te, side, signs) == SIDE_BY_SIDE else 1
        scene = postbuckling_scene(te, side, signs=signs, A_max=A_max, **{"workers": workers, **changes})
        critical = pipeline.critical_of(scene, side, store)
        return scene, critical, pb.branch_runs(scene, side, critical, store, quiet=True, at_fold=at_fold)
    return get


def limit_point_runs(runs, te, sign, deltas):
    """The imperfect runs of t^e for these |delta A| on one side, each followed only to its first limit point
    (all that Koiter's law reads of it; on the coarse mesh the folds of t^e = 0.9's -KOITER_DELTAS are at A < 0.006)."""
    return [runs(te, signs=sign, A_max=KOITER_A_MAX, delta_A=d, at_fold=True)[2][0] for d in deltas]


def by_sign(found):
    return {run.sign: run.result for run in found}


@pytest.mark.parametrize("te", [0.95, 1.0])
def test_odd_mode_pitchfork_is_symmetric_and_subcritical(runs, te):
    _, critical, found = runs(te)
    assert critical["m"] == 5
    results = by_sign(found)
    assert [run.label for run in found] == ["dA+1e-05", "dA-1e-05"]
    # symmetric under delta A -> -delta A: the same P̄(A) on both branches (the mesh is mirror symmetric and
    # P_5 is odd)
    grid = np.linspace(0.01, 0.1, 10)
    assert np.max(np.abs(analysis.pressure_at(results[1], grid) - analysis.pressure_at(results[-1], grid))) < 5e-4
    for result in results.values():
        assert result.status == "stopped"  # A > A_STOP
        P = result.branch.column("P")
        fold = result.branch.events("fold")
        assert fold, "the imperfect path of a subcritical pitchfork turns at a limit point"
        # leaves within 1% of the impedance threshold, then P̄ rises (less compression) as A grows
        assert departure(result) == pytest.approx(critical["P"], rel=1e-2)
        assert P[-1] > min(P) + 0.05 * abs(critical["P"])
        # stable before the fold, unstable beyond it: one negative eigenvalue of the pressure-controlled tangent
        after = result.branch.points.index(fold[0])
        assert all(pt.data["n_unstable"] == 0 for pt in result.branch.points[:after])
        assert all(pt.data["eig0"] < 0 < pt.data["eig1"] and pt.data["n_unstable"] == 1
                   for pt in result.branch.points[after + 1:])
        sign = math.copysign(1, result.branch[0].data["A_signed"])
        assert np.all(np.sign(result.branch.column("A_signed")[1:]) == sign)


def test_even_mode_bifurcation_is_transcritical(runs):
    _, critical, found = runs(0.9)
    assert critical["m"] % 2 == 0
    results = by_sign(found)
    # the two branches differ: at the same amplitude the pressures differ by far more than the tolerance
    grid = np.linspace(0.02, 0.1, 9)
    assert np.min(np.abs(analysis.pressure_at(results[1], grid) - analysis.pressure_at(results[-1], grid))) > 0.01
    # +delta A bends onto the bifurcated branch within 1% of the threshold (+0.70% and -0.79% at the paper's
    # delta A on this mesh)
    offsets = [departure(results[s]) / critical["P"] - 1 for s in (1, -1)]
    assert offsets[0] == pytest.approx(0.0070, abs=5e-4) and offsets[1] == pytest.approx(-0.0079, abs=5e-4)
    # -delta A turns at once, at an imperfect limit point that moves like delta A^(1/2) (Koiter): fitted to
    # the limit points of five runs, the threshold of the model without imperfection matches the impedance one
    study = analysis.koiter_fit(limit_point_runs(runs, 0.9, "-", KOITER_DELTAS), "transcritical")
    fit = study["fit"]
    assert fit.residual < 1e-4
    assert fit.P_c == pytest.approx(critical["P"], rel=5e-3)
    # the limit points approach it as delta A falls; the perfect mesh's own imperfection in the mode (of the
    # other sign) is smaller than the paper's delta A, which therefore chooses the branch
    assert np.all(np.diff(np.abs(study["P_fold"])) < 0)
    assert 0 < fit.eps < 1e-5


def test_normal_form_of_the_odd_pitchfork_predicts_its_branches_and_imperfection_law(runs, store):
    """Koiter's normal form from the FE energy at the m = 5 crossing of t^e = 1 (perfect mesh): a subcritical
    pitchfork with P̄ - P̄_c = kappa A^2 and imperfect limit points P̄_s - P̄_c = C |delta|^(2/3), C from b4,
    c2 and the force f of the imperfection on the mode.  Checked against the branches: the imperfect branches
    follow P̄ - P̄_c = alpha/A + kappa A^2 + q A^4 (Koiter's imperfect branch) with the predicted kappa (10%,
    A in [0.006, 0.03]); and against the runs at three delta A: exponent 2/3 (0.02) and the limit points
    themselves (3%)."""
    scene, critical, found = runs(1.0)
    law = pb.normal_form(scene, "compression", critical, store)
    assert law["kind"] == "pitchfork-subcritical" and law["m"] == 5 and law["exponent"] == pytest.approx(2 / 3)
    kappa = law["normal_form"]["curvature_d2p_dA2"] / 2
    for run in found:
        A, P = bifurcated(run.result)
        near = (A >= 0.006) & (A <= 0.03)
        coef, *_ = np.linalg.lstsq(np.column_stack([1 / A[near], A[near] ** 2, A[near] ** 4]), P[near] - law["P"],
                                   rcond=None)
        assert coef[1] == pytest.approx(kappa, rel=0.1)
    deltas = np.array([3e-6, 1e-5, 3e-5])
    folds = np.array([analysis.limit_point(run.result) for run in limit_point_runs(runs, 1.0, "+", deltas)])
    rise = folds - law["P"]  # subcritical: the limit points come before the threshold
    assert np.all(rise > 0)
    assert np.polyfit(np.log(deltas), np.log(rise), 1)[0] == pytest.approx(2 / 3, abs=0.02)
    assert rise == pytest.approx(law["C"] * deltas ** (2 / 3), rel=3e-2)


def test_normal_form_of_the_even_mode_predicts_its_slope_and_koiter_law(runs, store):
    """At the m = 4 near miss of t^e = 0.9 the cubic term a3 does not vanish: transcritical, P̄ - P̄_c = s A
    (signed) near the threshold, limit points on the -delta A side at C |delta|^(1/2).  Checked against the two
    imperfect branches (a joint fit of P̄ = P̄_0 + alpha/|A| + s A + q A^2 over 0.005 <= |A| <= 0.03: s within 10%)
    and against Koiter's law fitted to the limit points of five runs (C within 10%)."""
    scene, critical, found = runs(0.9)
    law = pb.normal_form(scene, "compression", critical, store)
    assert law["kind"] == "transcritical" and law["m"] == 4 and law["exponent"] == 0.5
    form = law["normal_form"]
    assert abs(form["a3"]) > 0.1 * form["a3_cells"]  # no cancellation (measured 0.51 of the cells' magnitudes)
    A = np.concatenate([run.result.branch.column("A_signed") for run in found])
    P = np.concatenate([run.result.branch.column("P") for run in found])
    near = (np.abs(A) >= 0.005) & (np.abs(A) <= 0.03)
    X = np.column_stack([np.ones(near.sum()), 1 / np.abs(A[near]), A[near], A[near] ** 2])
    coef, *_ = np.linalg.lstsq(X, P[near], rcond=None)
    assert coef[2] == pytest.approx(law["normal_form"]["slope_dp_dA"], rel=0.1)
    koiter = limit_point_runs(runs, 0.9, "-", KOITER_DELTAS)
    assert analysis.koiter_fit(koiter, "transcritical")["fit"].C == pytest.approx(law["C"], rel=0.1)


def test_half_space_criterion_at_a_local_state():
    """The local form of the impedance method's half-space limit (`analysis.half_space_function`): an equibiaxial
    state maps onto itself, and plane strain of a neo-Hookean solid without field or load has Biot's root
    lambda = 0.5437 (his 0.5437: the ratio lambda_w/lambda_n = 0.2956); a follower pressure does not move it (an
    incompressible half-space), the field does."""
    from reproduction.physics import impedance
    from reproduction.scene import Material

    for lam, G, d, P in ((0.7, 97.2, 0.2, -0.5), (0.8, math.inf, 0.0, 0.0), (0.66, 97.2, 0.3, 0.1)):
        states = impedance.WallStates(R_i=np.ones(1), R_m=np.full(1, 2.0), r_i=np.array([lam]),
                                      Q=np.array([d * lam**2]), P=np.array([P]), material=Material(Gd=G, Ge=G),
                                      has_de_layer=True, has_elastic_layer=False)
        assert float(analysis.half_space_function(lam, lam, d, P, G)) == pytest.approx(
            float(impedance.surface_bifurcation_function(states)[0]), rel=1e-10)
    biot = analysis.surface_stretch_limit(1.0, 0.0, 0.0, math.inf)
    assert biot == pytest.approx(0.5437, abs=1e-4)
    assert analysis.surface_stretch_limit(1.0, 0.0, -0.6, math.inf) == pytest.approx(biot, abs=1e-8)
    assert analysis.surface_stretch_limit(1.0, 0.3, 0.0, math.inf) > biot + 1e-3


def test_even_mode_protrudes_at_the_equator_or_closes_the_poles(runs):
    """Section 5.3 (Fig. 10): +delta A forms a protrusion along the equator; on -delta A the poles collapse until
    they touch (followed to a gap of 0.02 R_o: the model has no contact), with the pressure still compressive."""
    scene, _, (plus,) = runs(0.9, signs="+")
    bulge = analysis.bulge_angle(plus, A_STOP)
    assert bulge["theta_deg"] == pytest.approx(90.0, abs=3.0) and bulge["A"] == pytest.approx(A_STOP, abs=0.01)
    _, _, (minus,) = runs(0.9, signs="-", A_max=1.0)
    end = minus.result.branch[-1]
    assert minus.result.status == "stopped" and end.data["pole_gap"] < scene.postbuckling.pole_gap_min
    assert 0.5 < end.data["A"] < 1.0 and end.p < 0


def test_instability_report_finds_the_compressed_inner_face_of_the_fold(runs):
    """The report of the tangent (what a branch records where it stops): on the +delta A branch of t^e = 0.9 the
    wall is most compressed on the inner face at the equator, the root of the protrusion, where the paper mesh
    stops (docs/postbuckling.md); the unloaded balloon's lowest mode is a global one.  The branch to A = 0.08 is
    the stored one to A = 0.12, cut: its problem is built only now, for the report."""
    scene, _, (run,) = runs(0.9, signs="+", A_max=0.08)
    result, problem = run.result, run.problem
    assert result.branch[-1].data["A"] > 0.08 and result.branch[-2].data["A"] <= 0.08
    start = analysis.instability_report(problem, result.branch.state(0), result.branch[0].p)
    assert not start["localised"] and start["eigenvalue"] > 0 and start["n_unstable"] == 0
    assert start["min_stretch"] > 0.98  # nearly unstrained at P̄ = 0
    end = analysis.instability_report(problem, result.branch.state(-1), result.branch[-1].p)
    assert end["n_unstable"] >= 1 and end["eigenvalue"] < 0  # beyond the limit point
    assert end["min_stretch_R"] == pytest.approx(scene.geometry.R_i, abs=0.01)  # on the inner face ...
    assert end["min_stretch_theta_deg"] == pytest.approx(90.0, abs=3.0)  # ... at the equator
    assert end["min_stretch"] < 0.8


def test_extension_necking_of_the_de_monolayer(runs):
    _, critical, (run,) = runs(1.0, "extension", signs="+")
    assert critical["m"] == 1
    result = run.result
    assert departure(result) == pytest.approx(critical["P"], rel=1e-2)
    # the path passed the snap-through fold of P̄ before necking
    assert result.branch.events("fold")[0].p > critical["P"]
    # progressive thinning: the thinnest point of the wall thins monotonically along the branch
    A = result.branch.column("A")
    ratio = result.branch.column("thickness_min") / result.branch.column("thickness_max")
    beyond = A > 1e-2
    assert np.all(np.diff(ratio[beyond]) < 0)
    assert ratio[-1] < 0.85


def test_stored_branches_read_back_cut_or_resumed_as_fresh_runs(tmp_path):
    """A branch in the store answers a request with a stricter stop by its points up to that stop, without
    computing (a hit); a request that goes further resumes it from its last points (a miss); both are, point for
    point, the runs made from scratch with those stops."""
    store = Store(tmp_path)
    ask = lambda A_max, where: pb.branch_runs(postbuckling_scene(1.0, signs="+", A_max=A_max), "compression",
                                              critical, where, quiet=True)[0]
    critical = pipeline.critical_of(postbuckling_scene(1.0), "compression", store)
    first = ask(0.03, store)
    hits, misses = store.hits, store.misses
    cut = ask(0.015, store)
    assert (store.hits - hits, store.misses - misses) == (2, 0)  # the mode and the branch: nothing computed
    assert cut.csv == first.csv and cut.result.status == "stopped"
    longer = ask(0.05, store)
    assert store.misses - misses == 1  # the branch grew
    for stored, A_max in ((cut, 0.015), (longer, 0.05)):
        fresh = ask(A_max, Store(None))
        assert stored.result.status == fresh.result.status == "stopped"
        assert len(stored.result.branch) == len(fresh.result.branch)
        for column in ("P", "A", "ds", "n_unstable"):
            assert np.array_equal(stored.result.branch.column(column), fresh.result.branch.column(column)), column
        # the eigenvalues come from inverse subspace iteration started, on a resumed run, afresh (from SLEPc) at the
        # resumed point: they agree to its tolerance (1e-8 relative change per iteration)
        assert np.allclose(stored.result.branch.column("eig0"), fresh.result.branch.column("eig0"), rtol=1e-7)
    # the summary of the postbuckling command, from the store alone
    summary = pb.follow(postbuckling_scene(1.0, signs="+", A_max=0.05), "compression", critical, store, quiet=True)
    (row,) = summary["branches"]
    assert summary["m"] == 5 and summary["method"] == "imperfect" and summary["dofs"] == 3303
    assert row["branch"] == "dA+1e-05" and row["delta_A"] == 1e-5 and row["points"] == len(longer.result.branch)
    assert row["departure_offset"] == pytest.approx(row["departure_P"] / critical["P"] - 1)
    assert row["csv"] == longer.csv and row["end"] is None


def test_large_steps_jump_over_the_turning_point_unless_safeguarded(runs, store):
    """The known trap: the DE monolayer in compression with the authors' settings (secant predictor, fixed
    ds = 0.01, no other step control) passes the threshold and stays on the fundamental path; the safeguarded
    step control follows the subcritical branch through its turning point."""
    scene = postbuckling_scene(1.0)
    critical = pipeline.critical_of(scene, "compression", store)
    vector = pb.critical_mode(scene, "compression", critical, store)
    bare = pb.settings(scene, "compression", ds=0.01, ds_max=0.01, growth=1.0, safeguards=False, max_steps=14,
                       predictor="secant", reuse_factorisation=False)
    problem = pb.problem_for(scene, "compression", critical, 1e-5, vector)
    jumped = continuation.pseudo_arclength(problem, ramp(problem, "V", 0.3), 0.0, bare, quiet=True)
    P, A = jumped.branch.column("P"), jumped.branch.column("A")
    assert P[-1] < 2 * critical["P"]  # far past the threshold ...
    assert np.max(A) < 2e-3  # ... with no buckle: the bifurcated branch was never visited
    assert jumped.branch[-1].data["eig1"] < 0  # on an unstable path, silently

    safe = pb.settings(scene, "compression", ds=0.01, ds_max=0.01, max_steps=60)
    problem = pb.problem_for(scene, "compression", critical, 1e-5, vector)
    followed = continuation.pseudo_arclength(problem, ramp(problem, "V", 0.3), 0.0, safe,
                                             stop=lambda pt: pt.data["A"] > 0.05, quiet=True)
    assert followed.status == "stopped" and followed.rejected > 0
    (fold,) = followed.branch.events("fold")
    assert fold.p == pytest.approx(critical["P"], rel=1e-2)
    assert followed.branch[-1].p > fold.p


def test_switching_along_the_null_vector_matches_the_imperfect_branches(runs, store):
    """Beyond the paper: on the perfect mesh the m = 5 crossing of the DE monolayer is an exact pitchfork, located
    by the detection on the path; the branches followed from it along +-phi coincide with the imperfect branches
    away from the threshold.  An even critical mode is refused."""
    _, critical, found = runs(1.0)
    imperfect = by_sign(found)[1]
    scene = postbuckling_scene(1.0, method="switch", A_max=A_STOP)
    summary = pb.follow(scene, "compression", critical, store, quiet=True)
    assert summary["crossing_m"] == 5 and summary["crossing_P"] == pytest.approx(critical["P"], rel=1e-2)
    assert summary["fundamental_csv"].endswith(".csv")
    switched = pb.branch_runs(scene, "compression", critical, store, quiet=True)
    assert [run.label for run in switched] == ["phi+", "phi-"]
    grid = np.linspace(0.05, 0.1, 6)
    for run in switched:
        assert np.max(np.abs(analysis.pressure_at(run.result, grid) - analysis.pressure_at(imperfect, grid))) < 2e-3
        assert math.copysign(1, run.result.branch[-1].data["A_signed"]) == run.sign and run.delta_A is None
    even = postbuckling_scene(0.9, method="switch")
    with pytest.raises(InputError, match="even"):
        pb.branch_runs(even, "compression", pipeline.critical_of(even, "compression", store), store)


def test_impedance_mode_shape_and_fe_eigenvector_perturb_alike(runs):
    """The paper perturbs the mesh by the linear analysis' mode (here the impedance method's mode shape); the FE
    critical eigenvector used elsewhere gives the same branch: the limit point of the DE monolayer in
    compression to 1e-4 and P̄(A) to 1e-3."""
    _, _, (paper_way,) = runs(1.0, signs="+", shape="impedance")
    _, _, found = runs(1.0)
    ours = by_sign(found)[1]
    (fold_paper,), (fold_ours,) = paper_way.result.branch.events("fold"), ours.branch.events("fold")
    assert fold_paper.p == pytest.approx(fold_ours.p, abs=1e-4)
    grid = np.linspace(0.02, 0.1, 5)
    assert np.max(np.abs(analysis.pressure_at(paper_way.result, grid) - analysis.pressure_at(ours, grid))) < 1e-3


MPI_SCRIPT = """
import json
from mpi4py import MPI
from reproduction import continuation
from reproduction.studies import postbuckling as pb
from reproduction.fem.axisymmetric.problem import ramp
from reproduction.paper import postbuckling_scene
scene = postbuckling_scene(1.0, shape="legendre")
problem = pb.problem_for(scene, "compression", {"m": 5}, 1e-5)
result = continuation.pseudo_arclength(problem, ramp(problem, "V", 0.3), 0.0,
                                       pb.settings(scene, "compression", max_steps=8), quiet=True)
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
