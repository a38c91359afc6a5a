"""Stability under charge, gas and volume control in the finite elements (fem/axisymmetric/controls.py,
docs/incremental.md §10).

The Schur complements of the bordered tangents are derivatives along the load path (the module docstring):
checked against the radially symmetric solution at one state, and their sign changes, which move an unstable
direction out of the count, against the limit points of each control along a continued fundamental branch.
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction import continuation  # noqa: E402
from reproduction.errors import InputError  # noqa: E402
from reproduction.fem.axisymmetric import controls, normal_form  # noqa: E402
from reproduction.fem.axisymmetric.mesh import Density  # noqa: E402
from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions  # noqa: E402
from reproduction.fem.axisymmetric.problem import BalloonProblem, ramp  # noqa: E402
from reproduction.physics import radial  # noqa: E402
from reproduction.scene import Geometry, Loading, Material  # noqa: E402

BILAYER = Geometry(0.9, 0.9)
MAT = Material(mu_ratio=10.0)
SMALL = Density(arc=32, per_thickness=20.0)


def _derivative(f, x, h=1e-6):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.fixture(scope="module")
def inflated_bilayer():
    """The bilayer on the small mesh at V̄ = 0.3, P̄ = 0.05 (model, problem, lambda_bar)."""
    model = BalloonModel(BILAYER, MAT, ModelOptions(mesh=SMALL))
    problem = BalloonProblem(model, "P", track=0)
    ramp(problem, "V", 0.3)
    ramp(problem, "P", 0.05)
    return model, problem, model.mean_inner_stretch()


def test_schur_complements_are_the_derivatives_along_the_radial_path(inflated_bilayer):
    """S_volume = -dv_cav/dP̄, S_gas = -(v_cav + v_res)/P̄ - dv_cav/dP̄ (V̄ held) and S_charge = -dq/dV̄ (P̄ held),
    q = 4 pi (R_m - R_i) Q̄, against the radial solution at the same mean stretch (2% on the small mesh, as the
    continuation's tangent in tests/test_fem_model.py)."""
    model, problem, lam = inflated_bilayer
    g, V, P = BILAYER, 0.3, 0.05
    x = problem.state()
    dP_dlam = _derivative(lambda l: radial.pressure(l, V, g, MAT), lam)
    dv_dP = 4 * math.pi * g.R_i**3 * lam**2 / dP_dlam
    assert controls.schur_complement(problem, x, P, ("volume",))[0, 0] == pytest.approx(-dv_dP, rel=2e-2)
    reservoir = 2.0
    v_gas = model.cavity_volume() + 4 * math.pi / 3 * reservoir
    S_gas = controls.schur_complement(problem, x, P, ("gas",), reservoir)[0, 0]
    assert S_gas == pytest.approx(-v_gas / P - dv_dP, rel=2e-2)
    # charge: Q̄ = V̄ q(lambda) along P̄(lambda, V̄) = P̄ held
    dlam_dV = -_derivative(lambda v: radial.pressure(lam, v, g, MAT), V) / dP_dlam
    dQ_dV = (radial.charge_per_voltage(lam, g)
             + V * _derivative(lambda l: radial.charge_per_voltage(l, g), lam) * dlam_dV)
    q_scale = 4 * math.pi * (g.R_m - g.R_i)
    assert controls.charge_of(model) == pytest.approx(q_scale * V * radial.charge_per_voltage(lam, g), rel=2e-3)
    S_Q = controls.schur_complement(problem, x, P, ("Q",))[0, 0]
    assert S_Q == pytest.approx(-q_scale * dQ_dV, rel=2e-2)
    # a stable state stays stable under every control (all three complements negative here)
    assert S_gas < 0 and S_Q < 0
    assert [controls.unstable_count(problem, x, P, hold, reservoir) for hold in ((), ("Q",), ("gas",), ("volume",),
                                                                                   ("gas", "Q"))] == [0] * 5


def test_bad_controls_are_input_errors(inflated_bilayer):
    model, problem, _ = inflated_bilayer
    x = problem.state()
    with pytest.raises(InputError, match="knows"):
        controls.unstable_count(problem, x, 0.05, ("charge",))
    with pytest.raises(InputError, match="one of them"):
        controls.unstable_count(problem, x, 0.05, ("gas", "volume"))
    with pytest.raises(InputError, match="positive pressure"):
        controls.unstable_count(problem, x, -0.05, ("gas",))


def test_pressure_maximum_is_unstable_under_pressure_and_stable_under_volume_control():
    """The DE monolayer t^d = 0.9 at V̄ = 0.3, continued in P̄ through its pressure maximum: past it the pressure
    count gains the m = 0 direction and the volume count never does (the same states); the gas count (a reservoir
    v̄_res = 10) gains it only past the maximum of the gas amount P̄ (v̄_cav + v̄_res), a little further on."""
    g, mat, V, reservoir = Geometry(0.9, 1.0), Material(), 0.3, 10.0
    model = BalloonModel(g, mat, ModelOptions(mesh="coarse"))
    ramp(BalloonProblem(model, "P", track=0), "V", V)
    ramp(BalloonProblem(model, "P", track=0), "P", 0.02)
    problem = BalloonProblem(model, "P", track=0, nev=4, holds=("volume", "gas"), reservoir=reservoir)
    fold = radial.pressure_limit_points(V, g, mat, lambda_range=(1.0, 2.0))[0].lambda_i
    gas = lambda l: radial.pressure(l, V, g, mat) * ((l * g.R_i) ** 3 + reservoir)
    gas_fold = brentq(lambda l: _derivative(gas, l), fold, fold + 0.3)
    assert 0.1 < gas_fold - fold < 0.2  # 0.142
    s = continuation.Settings(ds=0.03, ds_max=0.05, direction=1, max_steps=80)
    result = continuation.pseudo_arclength(problem, problem.state(), 0.02, s, quiet=True,
                                           stop=lambda pt: pt.data["lambda_bar"] > gas_fold + 0.08)
    lam = result.branch.column("lambda_bar")
    n, n_vol, n_gas = (result.branch.column(c) for c in ("n_unstable", "n_unstable_volume", "n_unstable_gas"))
    m0 = (lam > fold + 0.01).astype(int)                  # the m = 0 direction under pressure control
    clear = (np.abs(lam - fold) > 0.01) & (np.abs(lam - gas_fold) > 0.01)
    assert np.any(clear & (lam < fold)) and np.any(clear & (lam > fold) & (lam < gas_fold))
    assert np.any(lam > gas_fold + 0.01)
    assert np.all(n[clear] >= m0[clear])
    assert np.all(n_vol[clear] == n[clear] - m0[clear])
    assert np.all(n_gas[clear] == n[clear] - m0[clear] + (lam[clear] > gas_fold))


def test_voltage_maximum_is_unstable_under_voltage_and_stable_under_charge_control():
    """The DE monolayer t^d = 0.9 at P̄ = 0, continued in V̄ through its voltage maximum (radial: lambda_i =
    1.300699): past it the voltage count gains the m = 0 direction and the charge count does not, while the
    necking (m = 1, a property of the state, 2e-4 earlier) stays in both."""
    g, mat = Geometry(0.9, 1.0), Material()
    model = BalloonModel(g, mat, ModelOptions(mesh="coarse"))
    ramp(BalloonProblem(model, "V", track=0), "V", 0.3)
    problem = BalloonProblem(model, "V", track=0, nev=4, holds=("Q",))
    fold = radial.voltage_limit_points(0.0, g, mat, lambda_range=(1.0, 2.0))[0].lambda_i
    s = continuation.Settings(ds=0.03, ds_max=0.05, direction=1, max_steps=80)
    result = continuation.pseudo_arclength(problem, problem.state(), 0.3, s, quiet=True,
                                           stop=lambda pt: pt.data["lambda_bar"] > fold + 0.15)
    lam = result.branch.column("lambda_bar")
    n, n_Q = result.branch.column("n_unstable"), result.branch.column("n_unstable_Q")
    clear = np.abs(lam - fold) > 0.01
    assert np.any(clear & (lam < fold)) and np.any(clear & (lam > fold))
    past = (lam[clear] > fold).astype(int)
    assert np.all(n[clear] >= 2 * past)                    # m = 0 and the necking past the maximum
    assert np.all(n_Q[clear] == n[clear] - past)


@pytest.fixture(scope="module")
def necked_branches(tmp_path_factory):
    """The two necked branches of Fig. 12 (DE monolayer t^d = 0.9, V̄ = 0.3, both signs of delta A, coarse mesh),
    counted under charge and gas control too: (the answer, [Branch])."""
    from pathlib import Path

    from reproduction import paper, pipeline
    from reproduction.continuation.branch import Branch
    from reproduction.store import Store

    # workers=1: the branches in this process, one after the other (the same branches; the suite's workers already
    # fill the cores, and a pool's processes would each load the FE stack and build the model again)
    scene = paper.postbuckling_scene(1.0, side="extension", mesh="coarse", controls=("Q", "gas"), workers=1)
    answer = pipeline.run(scene, Store(tmp_path_factory.mktemp("necked")))["postbuckling"]["extension"]
    return answer, [Branch.load(Path(run["csv"]).with_suffix("")) for run in answer["branches"]]


def test_the_necked_branch_is_unstable_under_pressure_and_stable_under_charge_control(necked_branches):
    """Liang & Cai (2015, a membrane) find the bifurcated shapes unstable under pressure or voltage control and
    stable under charge or gas-mass control.  The DE monolayer t^d = 0.9 of Fig. 12 (V̄ = 0.3, both signs of
    delta A, coarse mesh): past the necking (|A| > 0.005) every point has one unstable direction under P̄ and V̄
    and none when the charge replaces the voltage; with the gas (no reservoir) replacing the pressure the necked
    shape is stable at first and unstable from |A| about 0.02-0.03 on (found: so a thick wall keeps Liang & Cai's
    charge statement, and their gas statement only near the bifurcation: the normal form's test below says why)."""
    answer, branches = necked_branches
    assert answer["m"] == 1 and len(branches) == 2
    for branch in branches:
        A = np.abs(branch.column("A"))
        necked = A > 0.005
        assert necked.sum() >= 10 and A.max() > 0.25
        n, n_Q, n_gas = (branch.column(c)[necked] for c in ("n_unstable", "n_unstable_Q", "n_unstable_gas"))
        assert np.all(n == 1) and np.all(n_Q == 0)
        assert np.all(n_gas[A[necked] < 0.015] == 0) and np.all(n_gas[A[necked] > 0.05] == 1)


def test_normal_forms_under_volume_and_gas_control_predict_the_necked_branch(necked_branches):
    """The necking of Fig. 12 detected along paths that step P̄, the volume v̄ and the gas amount n̄ = P̄ v̄ (no
    reservoir), V̄ = 0.3 held: one state, and three normal forms, the last two by the bordered solve
    (`normal_form.koiter` on a `ControlledProblem`).  A control re-parametrises the same states (V̄ is held in
    all three), so each predicts the curvature of its own load along the branch that pressure control followed:
    the imperfect branches' P̄, v̄ and n̄ fitted as y_0 + alpha/A + kappa A^2 + q A^4 over 0.01 <= A <= 0.05 give
    kappa within 5 % (found: 3 %, 3 %, 1 %).  Pressure control sees a supercritical pitchfork (P̄ falls along the
    path there, and so does P̄ on the branch), volume and gas control a subcritical one (v̄ and n̄ rise along the
    path and fall on the branch).  So under gas control the perfect necked branch is unstable; the stable
    necked states of the Liang & Cai test are the imperfect branch's, up to its limit point in n̄ (the largest
    n̄ on it), where the gas count turns from 0 to 1."""
    from reproduction import pipeline
    from reproduction.scene import FemSettings, Loading, Scene

    def first(control, **loading):
        scene = Scene(Geometry(0.9, 1.0), Material(), Loading(control=control, V=0.3, side="extension", **loading),
                      asks=("fem",), fem=FemSettings(mesh="coarse"))
        return pipeline.fem_answer(scene)["extension"]["first"]

    found = {"P": first("P"), "volume": first("volume"), "gas": first("gas", reservoir=0.0)}
    _, branches = necked_branches
    loads = {"P": lambda b: b.column("P"), "volume": lambda b: b.column("cavity_volume") / controls.VOLUME_UNIT,
             "gas": lambda b: b.column("P") * b.column("cavity_volume") / controls.VOLUME_UNIT}
    kinds = {"P": "pitchfork-supercritical", "volume": "pitchfork-subcritical", "gas": "pitchfork-subcritical"}
    for control, event in found.items():
        assert event["m"] == 1 and event["kind"] == kinds[control]
        assert event["lambda_i"] == pytest.approx(found["P"]["lambda_i"], abs=1e-6)
        form = event["normal_form"]
        assert form["second_order_residual"] < 1e-4 and abs(form["a3"]) < 1e-6 * abs(form["b4"])
        # odd: a3 is the cancellation of the mesh's halves (measured 1e-8 to 1.4e-6 of its cells' magnitudes)
        assert abs(form["a3"]) < normal_form.CANCELLATION * form["a3_cells"]
        kappa = form["curvature_d2p_dA2"] / 2
        for branch in branches:
            A, y = np.abs(branch.column("A")), loads[control](branch)
            near = (A >= 0.01) & (A <= 0.05)
            X = np.column_stack([np.ones(near.sum()), 1 / A[near], A[near] ** 2, A[near] ** 4])
            coef, *_ = np.linalg.lstsq(X, y[near], rcond=None)
            assert coef[2] == pytest.approx(kappa, rel=0.05), control
    for branch in branches:
        A, n, n_gas = np.abs(branch.column("A")), loads["gas"](branch), branch.column("n_unstable_gas")
        necked = A > 0.005
        k = int(np.argmax(np.where(necked, n, -np.inf)))  # the imperfect branch's limit point in n̄
        assert np.all(n_gas[necked & (A < A[k])] == 0) and np.all(n_gas[necked & (A > A[k])] == 1)


def test_counted_controls_are_checked_in_the_scene():
    from reproduction import paper
    from reproduction.scene import PostbucklingSettings

    with pytest.raises(InputError, match="unknown control"):
        PostbucklingSettings(controls=("charge",))
    with pytest.raises(InputError, match="count one of them"):
        PostbucklingSettings(controls=("gas", "volume"))
    with pytest.raises(InputError, match="goes with the gas"):
        PostbucklingSettings(reservoir=2.0)
    with pytest.raises(InputError, match="cannot pull"):
        paper.postbuckling_scene(0.9, side="compression", controls=("gas",))
    with pytest.raises(InputError, match="needs a DE layer and a voltage"):
        paper.postbuckling_scene(0.9, side="compression", controls=("Q",)).replace(loading={"V": 0.0})
    assert PostbucklingSettings(controls=["Q", "Q", "volume"]).controls == ("Q", "volume")


# --- paths that step the charge, the gas amount or the volume (fem/axisymmetric/controlled.py) ------------------------
def _controlled_path(control, stop_at, V=0.0, reservoir=0.0, ds_max=0.05):
    """The DE monolayer t^d = 0.9 on the coarse mesh, V̄ ramped first (gas, volume), continued in the control's
    parameter from the state reached until lambda_bar passes `stop_at`."""
    from reproduction.fem.axisymmetric.controlled import ControlledProblem

    g, mat = Geometry(0.9, 1.0), Material()
    model = BalloonModel(g, mat, ModelOptions(mesh="coarse"))
    if V:
        ramp(BalloonProblem(model, "P", track=0), "V", V)
    problem = ControlledProblem(BalloonProblem(model, "P", track=0, nev=4), control, reservoir)
    s = continuation.Settings(ds=0.02, ds_max=ds_max, direction=1, max_steps=120)
    result = continuation.pseudo_arclength(problem, problem.state(), problem.p, s, quiet=True,
                                           stop=lambda pt: pt.data["lambda_bar"] > stop_at)
    assert result.status == "stopped"
    return g, mat, result.branch


def test_charge_controlled_path_passes_the_voltage_maximum_without_a_fold():
    """Q̄ rises monotonically through the voltage maximum (radial: V̄ = 0.688821 at lambda_i = 1.300699), which
    the path meets as a maximum of the freed V̄, and past it the charge count stays one below the voltage count.
    (Just past the maximum the monolayer has several unstable modes m >= 1, the necking first, under either
    control; further on the coarse mesh's path leaves the fundamental branch among them, so it stops at 1.31.)"""
    g, mat, branch = _controlled_path("Q", 1.31, ds_max=0.05)
    lam, V, Q = branch.column("lambda_bar"), branch.column("V"), branch.column("p")
    assert branch.events("fold") == [] and np.all(np.diff(Q) > 0)
    peak = radial.voltage_limit_points(0.0, g, mat, lambda_range=(1.0, 2.0))[0]
    assert V.max() == pytest.approx(peak.V, rel=2e-3)   # the coarse mesh (Fig. 12's P̄_c is 1e-3 off on it)
    assert np.max(np.abs(Q - V * radial.charge_per_voltage(lam, g))) < 2e-3 * Q.max()
    assert np.max(np.abs(V - np.array([radial.voltage(l, 0.0, g, mat) for l in lam]))) < 2e-3
    n, n_Q = branch.column("n_unstable"), branch.column("n_unstable_Q")
    clear = np.abs(lam - peak.lambda_i) > 0.005
    past = (lam[clear] > peak.lambda_i).astype(int)
    assert np.all(n_Q[clear] == n[clear] - past) and np.any(past)


@pytest.fixture(scope="module")
def volume_path():
    return _controlled_path("volume", 1.55, V=0.3)


def test_volume_controlled_path_passes_the_pressure_maximum_stably(volume_path):
    """At V̄ = 0.3 the prescribed volume carries the balloon through the pressure maximum (radial: P̄ = 0.105858 at
    lambda_i = 1.405260) with no fold and no unstable direction, where pressure control has one."""
    g, mat, branch = volume_path
    lam, P = branch.column("lambda_bar"), branch.column("P")
    assert branch.events("fold") == [] and np.all(np.diff(branch.column("p")) > 0)
    peak = radial.pressure_limit_points(0.3, g, mat, lambda_range=(1.0, 2.0))[0]
    assert P.max() == pytest.approx(peak.P, rel=2e-3)
    assert np.max(np.abs(P - np.array([radial.pressure(l, 0.3, g, mat) for l in lam]))) < 2e-3
    assert np.all(branch.column("n_unstable_volume") == 0)
    assert np.all(branch.column("n_unstable")[lam > peak.lambda_i + 0.01] == 1)


def test_gas_controlled_path_folds_at_the_largest_gas_amount():
    """With a reservoir v̄_res = 10 at V̄ = 0.3 the gas amount n̄ = P̄ (v̄_cav + v̄_res) has its maximum 0.142 past the
    pressure maximum (radial): the gas-controlled path folds there (the snap-through of gas control), stable before
    under gas control and unstable after."""
    reservoir = 10.0
    g, mat, branch = _controlled_path("gas", 1.65, V=0.3, reservoir=reservoir)
    gas = lambda l: radial.pressure(l, 0.3, g, mat) * ((l * g.R_i) ** 3 + reservoir)
    fold = brentq(lambda l: _derivative(gas, l), 1.41, 1.7)
    folds = branch.events("fold")
    lam, n_gas = branch.column("lambda_bar"), branch.column("n_unstable_gas")
    k = branch.points.index(folds[0])           # the fold is flagged at the first point past it
    assert len(folds) == 1 and lam[k - 1] - 0.005 < fold < lam[k] + 0.005
    assert branch.column("p").max() == pytest.approx(gas(fold), rel=3e-3)
    assert np.all(n_gas[lam < fold - 0.01] == 0) and np.all(n_gas[lam > fold + 0.03] >= 1)


MPI_VOLUME_PATH = """
import json
from mpi4py import MPI
from tests.fem.test_fem_controls import _controlled_path
_, _, branch = _controlled_path("volume", 1.55, V=0.3)
if MPI.COMM_WORLD.rank == 0:
    print(json.dumps({"P": branch.column("P").tolist(), "n": branch.column("n_unstable_volume").tolist()}))
"""


def test_volume_controlled_path_is_the_same_on_two_ranks(volume_path):
    """The freed load lives on rank 0 and the border's dot products reduce over the ranks: the same path."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    done = subprocess.run(["mpirun", "-n", "2", sys.executable, "-c", MPI_VOLUME_PATH], capture_output=True,
                          text=True, timeout=600, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    data = json.loads([line for line in done.stdout.splitlines() if line.startswith("{")][0])
    _, _, branch = volume_path
    assert len(data["P"]) == len(branch) and data["n"] == branch.column("n_unstable_volume").tolist()
    assert np.max(np.abs(np.array(data["P"]) - branch.column("P"))) < 1e-9


def test_detection_along_a_charge_controlled_path_finds_the_necking_of_the_voltage_path():
    """The DE monolayer t^d = 0.9 at P̄ = 0: stepping the charge visits the states the voltage path visits, so
    the finite-element detection (SLEPc's m >= 1 eigenvalues, which a control does not change) finds the same
    first bifurcation, the necking m = 1, at the same state; the charge path has no fold there.  Its normal form is
    the bordered one (the freed load V̄): a pitchfork, its second-order correction solved."""
    from reproduction import pipeline
    from reproduction.scene import FemSettings, Loading, Scene

    base = Scene(Geometry(0.9, 1.0), Material(), Loading(control="V", side="extension"), asks=("fem",),
                 fem=FemSettings(mesh="coarse"))
    by_voltage = pipeline.fem_answer(base)["extension"]
    by_charge = pipeline.fem_answer(base.replace(loading={"control": "Q"}))["extension"]
    v, q = by_voltage["first"], by_charge["first"]
    assert v["m"] == q["m"] == 1 and by_charge["status"] == "bifurcation found"
    assert q["lambda_i"] == pytest.approx(v["lambda_i"], abs=1e-5)
    assert q["V"] == pytest.approx(v["V"], abs=1e-6) and q["P"] == pytest.approx(0.0, abs=1e-9)
    assert q["Q"] > 0 and q["kind"].startswith("pitchfork") and q["normal_form"]["second_order_residual"] < 1e-4
    assert by_charge["folds"] == []


def test_detection_along_a_gas_controlled_path_reports_its_fold():
    """The `fem` ask under gas control (V̄ = 0.3, v̄_res = 10): the gas amount's maximum is a fold of the path,
    bracketed by two of its points around the radial one and reported as a maximum with the larger amount."""
    from reproduction import pipeline
    from reproduction.scene import FemSettings, Loading, Scene

    g, mat, reservoir = Geometry(0.9, 1.0), Material(), 10.0
    scene = Scene(g, mat, Loading(control="gas", V=0.3, reservoir=reservoir, lambda_range=(0.9, 1.62)),
                  asks=("fem",), fem=FemSettings(mesh="coarse"))
    answer = pipeline.fem_answer(scene)["extension"]
    gas = lambda l: radial.pressure(l, 0.3, g, mat) * ((l * g.R_i) ** 3 + reservoir)
    fold = brentq(lambda l: _derivative(gas, l), 1.41, 1.7)
    (found,) = answer["folds"]
    lo, hi = found["lambda_i_bracket"]
    assert found["kind"] == "maximum" and lo - 0.005 < fold < hi + 0.005
    assert found["gas"] == pytest.approx(gas(fold), rel=3e-3)


# --- paths at a held charge or gas amount (controlled_problem.holding) ------------------------------------------
def _held_path(loading, flags=None):
    """The DE monolayer t^d = 0.9 on the coarse mesh along a path at a held charge or gas amount: (the `fem` answer,
    the radial states under the same loading at the path's lambda_bar, its radial limit points).  With `flags`
    the answer is the command line's (`detect ... --points --json`)."""
    from reproduction import pipeline
    from reproduction.physics import controls as radial_controls
    from reproduction.scene import FemSettings, Scene

    g, mat = Geometry(0.9, 1.0), Material()
    if flags is None:
        answer = pipeline.fem_answer(Scene(g, mat, loading, asks=("fem",), fem=FemSettings(mesh="coarse")))["extension"]
    else:
        done = subprocess.run([sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1", *flags,
                               "--side", "extension", "--mesh", "coarse", "--points", "--json"],
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        answer = json.loads(done.stdout)
    lam = np.array([p["lambda_bar"] for p in answer["points"]])
    return answer, radial_controls.states(lam, loading, g, mat), radial_controls.limit_points(loading, g, mat,
                                                                                           loading.lambda_range)


def _column(answer, key):
    return np.array([p[key] for p in answer["points"]])


def test_a_held_charge_loaded_by_pressure_follows_the_radial_solution_to_its_pressure_maximum():
    """The DE monolayer t^d = 0.9 with the charge Q̄ = 0.3 on its electrodes, inflated by the pressure: the path
    brings Q̄ there at P̄ = 0, then steps P̄ with the charge held (V̄ free).  Its states are the radial ones at that
    charge (`reproduction.physics.controls`: P̄ and V̄ to 1e-3, found 2e-4), and its pressure maximum, a fold of the
    stepped load, is the radial one at fixed Q̄ (bracketed by two points of the path; P̄ within 0.3 %)."""
    answer, states, (peak,) = _held_path(Loading(control="P", Q=0.3, side="extension", lambda_range=(0.9, 1.8)))
    assert answer["fixed"] == {"Q": 0.3} and peak["kind"] == "maximum"
    for key in ("P", "V"):
        assert np.max(np.abs(_column(answer, key) - states[key])) < 1e-3
    (fold,) = answer["folds"]
    lo, hi = fold["lambda_i_bracket"]
    assert fold["kind"] == "maximum" and lo - 0.005 < peak["lambda_i"] < hi + 0.005
    assert fold["P"] == pytest.approx(peak["P"], rel=3e-3)


def test_a_held_gas_amount_actuated_by_voltage_passes_its_voltage_maximum_and_necks():
    """A fixed amount of gas n̄ = 0.5 with a reservoir v̄_res = 10, actuated by the voltage: the path brings n̄
    there at V̄ = 0, then steps V̄ with the gas held (P̄ free).  The pressure is the gas's (n̄/(v̄_cav + v̄_res), 1e-5),
    the voltage the radial one at that gas amount (0.2 % above V̄ = 0.1, where V̄ = sqrt(...) is no longer
    sensitive to the mesh's stretch), the voltage maximum a fold of the path around the radial one, and past it the
    balloon necks (m = 1), with the normal form of the bordered problem.  Asked on the command line."""
    loading = Loading(control="V", gas_amount=0.5, reservoir=10.0, side="extension")
    answer, states, limits = _held_path(loading, ["--gas-amount", "0.5", "--reservoir", "10"])
    assert answer["fixed"] == {"gas": 0.5}
    P, V = _column(answer, "P"), _column(answer, "V")
    assert np.max(np.abs(P - states["P"])) < 1e-5
    assert np.max(np.abs(V - states["V"])[V > 0.1]) < 2e-3 * V.max()
    peak = next(lp for lp in limits if lp["kind"] == "maximum")
    (fold,) = answer["folds"]
    lo, hi = fold["lambda_i_bracket"]
    assert fold["kind"] == "maximum" and lo - 0.005 < peak["lambda_i"] < hi + 0.005
    assert fold["V"] == pytest.approx(peak["V"], rel=2e-3)
    first = answer["first"]
    assert first["m"] == 1 and first["lambda_i"] > peak["lambda_i"] and first["kind"].startswith("pitchfork")
    assert first["normal_form"]["second_order_residual"] < 1e-4
