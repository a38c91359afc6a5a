"""The continuation algorithm, the branch as data and branch switching, on small problems with known answers.

Problems (all gradients of an energy, so J is symmetric and its eigenvalues are real, as for the balloon):
* fold:           F = x^2 + p                                    (limit point at p = 0)
* balloon:        F = P̄(lambda_i; V̄ = 0.3) - p of `reproduction.physics.radial` (the snap-through of the DE monolayer)
* pitchfork:      x = (a, y), E = p a^2/2 - a^4/4 + c a^6/6 + y.Ay/2 - a^2 e.y/2 - delta a;  the bifurcated
                  branch is p = alpha a^2 - c a^4, alpha = 1 + e.A^-1 e/2 (subcritical: it leaves p = 0 towards
                  p > 0 where a = 0 is stable, and turns at p_fold = alpha^2/(4c), a_fold^2 = alpha/(2c))
* transcritical:  E = p a^2/2 - a^3/3 + y.Ay/2 - a^2 e.y/2;  bifurcated branch p = a + s a^2/2, s = e.A^-1 e
"""

import math

import numpy as np
import pytest

from reproduction import continuation
from reproduction.continuation import switching as branch_switching
from reproduction.continuation.branch import Branch
from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import radial
from reproduction.scene import Geometry, Material

RNG = np.random.default_rng(7)
N = 4
_M = RNG.standard_normal((N, N))
A_SPD = _M @ _M.T + N * np.eye(N)
E_VEC = RNG.standard_normal(N)
S_COUPLING = float(E_VEC @ np.linalg.solve(A_SPD, E_VEC))
QUINTIC = 2.0
ALPHA = 1 + S_COUPLING / 2
P_FOLD = ALPHA**2 / (4 * QUINTIC)
A_FOLD = math.sqrt(ALPHA / (2 * QUINTIC))


class DenseProblem:
    """A problem given by its residual and a dense symmetric Jacobian (the continuation's interface)."""

    def residual(self, x, p):
        raise NotImplementedError

    def J(self, x, p):
        raise NotImplementedError

    def jacobian(self, x, p):
        inverse = np.linalg.inv(np.atleast_2d(self.J(x, p)))
        self.factorisations = getattr(self, "factorisations", 0) + 1
        return lambda rhs: [inverse @ r for r in rhs]

    def inner(self, a, b):
        return float(np.dot(a, b))

    def observables(self, x, p):
        return {"a": float(x[0])}

    def eigenvalues(self, x, p):
        return np.linalg.eigvalsh(np.atleast_2d(self.J(x, p)))[:2]

    def null_vector(self, x, p):
        w, v = np.linalg.eigh(np.atleast_2d(self.J(x, p)))
        return v[:, np.argmin(np.abs(w))]


class Fold(DenseProblem):
    def residual(self, x, p):
        return x**2 + p

    def J(self, x, p):
        return np.diag(2 * x)

    def dF_dp(self, x, p):
        return np.ones(1)


class Pitchfork(DenseProblem):
    def __init__(self, delta=0.0):
        self.delta = delta

    def residual(self, x, p):
        a, y = x[0], x[1:]
        return np.r_[p * a - a**3 + QUINTIC * a**5 - a * (E_VEC @ y) - self.delta, A_SPD @ y - a**2 * E_VEC / 2]

    def J(self, x, p):
        a, y = x[0], x[1:]
        J = np.zeros((N + 1, N + 1))
        J[0, 0] = p - 3 * a**2 + 5 * QUINTIC * a**4 - E_VEC @ y
        J[0, 1:] = J[1:, 0] = -a * E_VEC
        J[1:, 1:] = A_SPD
        return J

    def dF_dp(self, x, p):
        return np.r_[x[0], np.zeros(N)]


class Transcritical(Pitchfork):
    def residual(self, x, p):
        a, y = x[0], x[1:]
        return np.r_[p * a - a**2 - a * (E_VEC @ y), A_SPD @ y - a**2 * E_VEC / 2]

    def J(self, x, p):
        a, y = x[0], x[1:]
        J = np.zeros((N + 1, N + 1))
        J[0, 0] = p - 2 * a - E_VEC @ y
        J[0, 1:] = J[1:, 0] = -a * E_VEC
        J[1:, 1:] = A_SPD
        return J


class RadialBalloon(DenseProblem):
    """The DE monolayer t^d = 0.9 at V̄ = 0.3 under pressure control: F = P̄(lambda_i) - p."""

    geometry, material, V = Geometry(0.9, 1.0), Material(), 0.3

    def residual(self, x, p):
        return np.atleast_1d(radial.pressure(x, self.V, self.geometry, self.material)) - p

    def J(self, x, p):
        h = 1e-30  # complex step: dP̄/dlambda_i exact to rounding
        return np.atleast_2d(np.imag(radial.pressure(x + 1j * h, self.V, self.geometry, self.material)) / h)

    def dF_dp(self, x, p):
        return -np.ones(1)

    def observables(self, x, p):
        return {"lambda_i": float(x[0])}


def on_pitchfork_branch(a, p):
    return np.abs(p - (ALPHA * a**2 - QUINTIC * a**4))


# --- folds ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("predictor", ["secant", "tangent"])
def test_passes_a_fold(predictor):
    s = continuation.Settings(ds=0.05, ds_max=0.2, direction=1, p_min=-1.01, predictor=predictor)
    result = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, s, quiet=True)
    x, p = result.branch.column("a"), result.branch.column("p")
    assert result.status == "left parameter range"
    assert np.max(np.abs(x**2 + p)) < 1e-9
    assert x[0] == pytest.approx(-1.0) and x[-1] > 1.0  # from one half of the parabola to the other
    (fold,) = result.branch.events("fold")
    assert abs(fold.p) < 1e-4 and abs(fold.data["a"]) < 1e-2  # bracketed by a step of at most locate_ds


def test_natural_continuation_stops_at_a_fold():
    s = continuation.Settings(ds=0.1, ds_min=1e-5, ds_max=0.2)
    result = continuation.natural(Fold(), np.array([-1.0]), -1.0, 1.0, s, quiet=True)
    assert result.status == "step too small"
    assert -1e-4 < result.branch[-1].p < 1e-12
    assert np.max(np.abs(result.branch.column("a") ** 2 + result.branch.column("p"))) < 1e-9


def test_natural_continuation_reaches_its_end():
    s = continuation.Settings(ds=0.1, ds_max=0.3)
    result = continuation.natural(Fold(), np.array([-2.0]), -4.0, -1.0, s, quiet=True)
    assert result.status == "reached end"
    assert result.branch[-1].p == -1.0 and result.branch[-1].data["a"] == pytest.approx(-1.0, abs=1e-9)


def test_balloon_snap_through_folds_match_the_radial_solution():
    """Both limit points of P̄(lambda_i) (maximum, then minimum) are passed, flagged and located (to 1e-7 in
    lambda_i by `locate_crossing`) where `radial.pressure_limit_points` puts them."""
    problem = RadialBalloon()
    expected = radial.pressure_limit_points(problem.V, problem.geometry, problem.material, lambda_range=(1.0, 6.5))
    assert [pt.kind for pt in expected] == ["maximum", "minimum"]
    s = continuation.Settings(ds=0.02, ds_max=0.2, direction=1, p_min=-0.1, max_steps=400, eigen_floor=1e-2)
    result = continuation.pseudo_arclength(problem, np.array([1.05]), float(problem.residual(np.array([1.05]), 0)[0]),
                                           s, stop=lambda pt: pt.data["lambda_i"] > 6.5, quiet=True)
    assert result.status == "stopped"
    folds = result.branch.events("fold")
    assert len(folds) == 2
    for found, exact in zip(folds, expected):
        assert found.data["lambda_i"] == pytest.approx(exact.lambda_i, abs=2e-3)  # bracketed by locate_ds
        located = branch_switching.locate_crossing(problem, result.branch, result.branch.points.index(found), s,
                                                   tol=1e-9)
        assert located.x[0] == pytest.approx(exact.lambda_i, abs=1e-7)
        assert located.p == pytest.approx(exact.P, abs=1e-10)
    assert np.all(np.abs(problem.residual(result.branch.column("lambda_i"), 0)
                         - result.branch.column("p")) < 1e-9)


# --- bifurcations and switching -------------------------------------------------------------------------
def _fundamental(problem, s):
    return continuation.pseudo_arclength(problem, np.zeros(N + 1), 1.0, s, quiet=True)


def test_pitchfork_detected_located_and_both_branches_followed():
    s = continuation.Settings(ds=0.05, ds_max=0.1, direction=-1, p_min=-0.5, p_max=2.0)
    fundamental = _fundamental(Pitchfork(), s)
    (event,) = fundamental.branch.events("bifurcation")
    assert abs(event.p) < 2e-3
    critical = branch_switching.locate_crossing(Pitchfork(), fundamental.branch,
                                                fundamental.branch.points.index(event), s, tol=1e-10)
    assert abs(critical.p) < 1e-8
    s2 = continuation.Settings(ds=0.01, ds_max=0.05, direction=1, p_min=-0.5, p_max=2.0)
    branches = branch_switching.switch_at(Pitchfork(), critical, s2, quiet=True)
    for sign, result in branches.items():
        a, p = result.branch.column("a"), result.branch.column("p")
        assert np.all(np.sign(a[1:]) == sign)  # the two halves of the pitchfork
        assert np.max(on_pitchfork_branch(a, p)) < 1e-7
        assert np.max(p) == pytest.approx(P_FOLD, abs=1e-5)  # subcritical: up to the turning point and back
        (fold,) = result.branch.events("fold")
        assert abs(abs(fold.data["a"]) - A_FOLD) < 0.02
        assert fold.data["eig0"] * result.branch[1].data["eig0"] < 0  # unstable before the fold only


def test_transcritical_branches_differ():
    s = continuation.Settings(ds=0.05, ds_max=0.1, direction=-1, p_min=-0.5, p_max=2.0)
    fundamental = _fundamental(Transcritical(), s)
    (event,) = fundamental.branch.events("bifurcation")
    critical = branch_switching.locate_crossing(Transcritical(), fundamental.branch,
                                                fundamental.branch.points.index(event), s, tol=1e-10)
    assert abs(critical.p) < 1e-8
    s2 = continuation.Settings(ds=0.01, ds_max=0.05, direction=1, p_min=-0.5, p_max=0.5)
    branches = branch_switching.switch_at(Transcritical(), critical, s2, quiet=True)
    ends = {}
    for sign, result in branches.items():
        a, p = result.branch.column("a"), result.branch.column("p")
        assert np.max(np.abs(p - (a + S_COUPLING * a**2 / 2))) < 1e-8
        ends[sign] = (a[1], p[1])
    # the two sides are not mirror images: p grows along a > 0 and falls along a < 0 (p = a + O(a^2))
    assert ends[1][0] > 0 and ends[1][1] > 0 and ends[-1][0] < 0 and ends[-1][1] < 0


def test_imperfection_selects_the_branch_of_its_sign():
    s = continuation.Settings(ds=0.02, ds_max=0.05, direction=-1, p_min=-0.3, p_max=2.0, max_steps=400)
    results = branch_switching.imperfect_branches(Pitchfork, lambda pb: np.zeros(N + 1), 0.5, s,
                                                  amplitudes=(1e-4, -1e-4), quiet=True)
    for delta, result in results.items():
        a, p = result.branch.column("a"), result.branch.column("p")
        far = np.abs(a) > 0.2
        assert np.all(np.sign(a[far]) == np.sign(delta))
        assert np.max(on_pitchfork_branch(a[far], p[far])) < 1e-3  # the imperfect path shadows the branch
        assert np.max(p[far]) == pytest.approx(P_FOLD, abs=1e-3)


# --- the known trap: a large step over the turning point of a subcritical branch ------------------------
def test_large_steps_jump_over_the_subcritical_turning_point_unless_safeguarded():
    """With the bare algorithm (Newton failure alone halves the step) a step of 0.2 passes the imperfect limit
    point and lands on the far side of the a ~ 0 path: the bifurcated branch is never visited.  With the
    safeguards (angle, corrector distance, eigenvalue changes) the same start follows it to its fold."""
    common = dict(direction=-1, p_min=-0.3, p_max=2.0, max_steps=300)
    bare = continuation.Settings(ds=0.2, ds_max=0.2, growth=1.0, safeguards=False, **common)
    jumped = continuation.pseudo_arclength(Pitchfork(1e-4), np.zeros(N + 1), 0.5, bare, quiet=True)
    assert np.max(np.abs(jumped.branch.column("a"))) < 0.01

    safe = continuation.Settings(ds=0.2, ds_max=0.2, **common)
    followed = continuation.pseudo_arclength(Pitchfork(1e-4), np.zeros(N + 1), 0.5, safe, quiet=True)
    a, p = followed.branch.column("a"), followed.branch.column("p")
    assert np.max(a) > 0.8
    assert np.max(p[a > 0.2]) == pytest.approx(P_FOLD, abs=1e-3)
    assert followed.rejected > 0  # the steps were refused, not silently taken


def test_short_steps_are_not_refused_for_their_turn():
    """Below unchecked_ds the angle test no longer refuses a step (no shorter step would resolve a singular
    point); such steps are flagged "sharp".  With an absurdly strict max_angle every step ends up so short."""
    s = continuation.Settings(ds=1e-3, ds_min=1e-7, ds_max=1e-3, direction=1, max_angle=1e-12, unchecked_ds=1e-4,
                              max_steps=5, growth=1.0)
    result = continuation.pseudo_arclength(Fold(), np.array([-0.1]), -0.01, s, quiet=True)
    assert result.status == "max steps" and result.rejected > 0
    steps = result.branch.points[1:]
    assert all(pt.data["ds"] <= 1e-4 and pt.data["event"] == "sharp" for pt in steps)
    assert np.max(np.abs(result.branch.column("a") ** 2 + result.branch.column("p"))) < 1e-9


# --- the bordered solve ------------------------------------------------------------------------------
def test_one_factorisation_per_corrector_iteration():
    problem = Fold()
    s = continuation.Settings(ds=0.05, direction=1, p_max=-0.2)
    result = continuation.pseudo_arclength(problem, np.array([-1.0]), -1.0, s, quiet=True)
    assert result.rejected == 0 and len(result.branch) > 5
    start = result.branch[0].data["newton"] + 1  # Newton at p0, then the tangent there
    iterations = [pt.data["newton"] for pt in result.branch.points[1:]]
    assert min(iterations) > 0
    # each corrector iteration factorises once (its two solves share it) and nothing else does
    assert problem.factorisations == start + sum(iterations)


class SlowNewton(Fold):
    """The fold with its Jacobian three times too large where |F| > basin (everywhere by default): there each
    Newton step goes a third of the way and the residual falls by about 2/3 (slower than `contraction`), as
    outside Newton's basin."""

    basin = 0.0

    def wrong(self, x, p) -> bool:
        """Where the Jacobian is three times too large."""
        return abs(x[0] ** 2 + p) > self.basin

    def J(self, x, p):
        return (3 if self.wrong(x, p) else 1) * super().J(x, p)


def test_a_corrector_that_does_not_contract_gives_up_after_stall_factorisations():
    s = continuation.Settings(ds=0.05, direction=1, stall_factorisations=3)
    x, p = np.array([-1.0]), -1.0
    direction = continuation.unit_vector(Fold(), s, np.array([0.5]), 1.0)  # the fold's tangent at p = -1
    problem = SlowNewton()
    with pytest.raises(ConvergenceError, match="stalled.*3 Newton steps in a row"):
        continuation.bordered_newton(problem, x + 0.05 * direction[0], p + 0.05 * direction[1], direction, s)
    assert problem.factorisations == 3
    unset = SlowNewton()  # without the setting it runs to max_iterations
    with pytest.raises(ConvergenceError, match="no convergence in 12 iterations"):
        continuation.bordered_newton(unset, x + 0.05 * direction[0], p + 0.05 * direction[1], direction,
                                     continuation.Settings(ds=0.05, direction=1))
    assert unset.factorisations == 12
    # with the true Jacobian the same prediction converges
    corr = continuation.bordered_newton(Fold(), x + 0.05 * direction[0], p + 0.05 * direction[1], direction, s)
    assert abs(corr.x[0] ** 2 + corr.p) < 1e-9


class NarrowBasin(SlowNewton):
    """Newton converges only close to the path (|F| < 2e-3): long steps fail, short ones converge."""

    basin = 2e-3


def narrow_basin_settings(**changes) -> continuation.Settings:
    return continuation.Settings(**{**dict(ds=0.05, ds_max=0.4, direction=1, p_min=-1.01, p_max=0.0,
                                           target_angle=1.0, max_angle=1.5, calm_points=3,
                                           stall_factorisations=3), **changes})


def test_after_a_failed_corrector_the_step_grows_again_only_after_calm_points():
    """Each point met after a failed corrector, and the next calm_points - 1, take no longer step than the one
    before.  Without the rule (calm_points = 0) the step doubles back at once to the length that failed, and
    fails again: more failures, more factorisations for the same path."""
    def run(calm_points):
        problem = NarrowBasin()
        result = continuation.pseudo_arclength(problem, np.array([-1.0]), -1.0,
                                               narrow_basin_settings(calm_points=calm_points), quiet=True)
        assert result.status == "left parameter range"
        assert np.max(np.abs(result.branch.column("a") ** 2 + result.branch.column("p"))) < 1e-9
        ds, failures = result.branch.column("ds"), result.branch.column("failures")
        assert 0 < np.nansum(failures) < result.rejected  # the others bracket the fold's zero eigenvalue
        held = [j for k in np.flatnonzero(failures > 0) for j in range(k, min(k + calm_points, len(ds) - 1))]
        return np.nansum(failures), problem.factorisations, [j for j in held if ds[j + 1] > ds[j]]

    calm, calm_cost, grown = run(3)
    assert grown == []
    eager, eager_cost, _ = run(0)
    # measured: 7 failed correctors and 175 factorisations with the rule, 13 and 191 without
    assert calm < eager and calm_cost < eager_cost


class BranchWindow(SlowNewton):
    """The fold with its Jacobian three times too large on a stretch of the path, -0.7 < x < -0.55, as near a
    branch point that an imperfect path passes: there every corrector stalls unless its prediction is very close."""

    def wrong(self, x, p) -> bool:
        return -0.7 < x[0] < -0.55


def test_held_steps_creep_into_a_stretch_where_correctors_fail_and_eager_ones_jump_it():
    """What the 3D O(2)+ path did with calm_points = 3 (docs/fem3d.md): each failure halves the step, the held
    step cannot grow back, and the points creep into the stretch at ever shorter steps.  Without the rule the
    step doubles back after a success and the next prediction lands past the stretch."""
    def run(calm_points):
        problem = BranchWindow()
        result = continuation.pseudo_arclength(problem, np.array([-1.0]), -1.0,
                                               narrow_basin_settings(calm_points=calm_points, max_steps=200),
                                               quiet=True)
        inside = np.count_nonzero((result.branch.column("a") > -0.7) & (result.branch.column("a") < -0.55))
        return result.status, inside, problem.factorisations

    held, held_inside, held_cost = run(3)
    eager, eager_inside, eager_cost = run(0)
    # measured: 200 points and 2164 factorisations held, without reaching the fold; 24 points in all and 67
    # factorisations eager, none of them inside the stretch
    assert held == "max steps" and held_inside > 100
    assert eager == "left parameter range" and eager_inside == 0 and eager_cost < held_cost / 10


def test_a_run_resumed_after_a_failed_corrector_steps_as_the_uninterrupted_one(tmp_path):
    """The failed-corrector counts that calm_points reads are saved with the branch."""
    whole = continuation.pseudo_arclength(NarrowBasin(), np.array([-1.0]), -1.0, narrow_basin_settings(), quiet=True)
    first_failure = int(np.flatnonzero(whole.branch.column("failures") > 0)[0])
    path = tmp_path / "narrow"  # stopped one point after its first failed corrector, then resumed
    continuation.pseudo_arclength(NarrowBasin(), np.array([-1.0]), -1.0,
                                  narrow_basin_settings(max_steps=first_failure + 1), branch=Branch(path), quiet=True)
    resumed = continuation.pseudo_arclength(NarrowBasin(), None, None, narrow_basin_settings(),
                                            branch=Branch.open(path), quiet=True)
    for column in ("p", "ds", "failures"):
        assert np.array_equal(resumed.branch.column(column), whole.branch.column(column), equal_nan=True), column


# --- persistence -----------------------------------------------------------------------------------------
def test_branch_is_saved_as_it_grows_and_resumes(tmp_path):
    path = tmp_path / "fold"
    s = continuation.Settings(ds=0.05, ds_max=0.2, direction=1, p_min=-1.01, max_steps=8)
    first = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, s,
                                          branch=Branch(path, parameter="P", parameters={"case": "fold"}),
                                          quiet=True)
    assert first.status == "max steps" and len(first.branch) == 9
    saved = Branch.load(path)
    assert saved.parameter == "P" and saved.parameters["case"] == "fold"
    assert np.allclose(saved.column("P"), first.branch.column("P"), rtol=0, atol=0)
    assert np.array_equal(saved.state(-1), first.branch.state(-1))
    # resume to the end of the range: the same path as one uninterrupted run
    s_more = continuation.Settings(ds=0.05, ds_max=0.2, direction=1, p_min=-1.01, max_steps=200)
    resumed = continuation.pseudo_arclength(Fold(), None, None, s_more, branch=Branch.open(path), quiet=True)
    whole = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, s_more, quiet=True)
    assert resumed.status == whole.status == "left parameter range"
    assert resumed.branch.column("a")[-1] > 1.0
    # the step state saved with the branch (next step, tangent) makes the resumed run take the very same steps
    for column in ("p", "a", "ds", "angle", "newton"):
        assert np.array_equal(resumed.branch.column(column), whole.branch.column(column)), column
    assert np.max(np.abs(resumed.branch.column("a") ** 2 + resumed.branch.column("P"))) < 1e-9
    assert len(Branch.load(path)) == len(resumed.branch)
    assert [int(v) for v in Branch.load(path).column("step")] == list(range(len(resumed.branch)))
    # other parameters: a new branch, not the saved one
    assert len(Branch.open(path, parameters={"case": "fold"})) == len(resumed.branch)
    assert len(Branch.open(path, parameters={"case": "another"})) == 0


def test_no_half_written_files(tmp_path, monkeypatch):
    """A crash while writing leaves the previous table intact and no temporary file behind."""
    path = tmp_path / "b"
    branch = Branch(path, parameters={"k": 1})
    branch.append(0.0, np.zeros(3), {"a": 1.0})
    before = branch.csv_path.read_text()

    class FailingWriter:  # writes part of a row, then the disk is full
        def __init__(self, f):
            self.f = f

        def writerow(self, row):
            self.f.write("0,1.0,")
            raise OSError("disk full")

    monkeypatch.setattr("reproduction.continuation.branch.csv.writer", FailingWriter)
    with pytest.raises(OSError):
        branch.append(1.0, np.ones(3), {"a": 2.0})
    monkeypatch.undo()
    assert branch.csv_path.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.csv", "b.states"]
    assert all(not p.name.startswith(".") for p in branch.states_dir.iterdir())


def test_keep_last_states_only(tmp_path):
    branch = Branch(tmp_path / "b", keep_states="last")
    for k in range(5):
        branch.append(float(k), np.full(2, k), {})
    assert sorted(p.name for p in branch.states_dir.iterdir()) == ["00003.npy", "00004.npy"]
    assert np.array_equal(Branch.load(tmp_path / "b").state(-1), np.full(2, 4.0))


def test_bad_settings_raise_input_error():
    with pytest.raises(InputError, match="predictor"):
        continuation.Settings(predictor="quartic")
    with pytest.raises(InputError, match="ds_min"):
        continuation.Settings(ds=1.0, ds_max=0.5)
    with pytest.raises(InputError, match="no saved branch"):
        Branch.load("/nonexistent/branch")


# --- events: test functions located on the path ------------------------------------------------------------
class Line(DenseProblem):
    """F = x - p: the path x = p, on which test functions of x are functions of the arclength."""

    def residual(self, x, p):
        return x - p

    def J(self, x, p):
        return np.eye(1)

    def dF_dp(self, x, p):
        return -np.ones(1)

    def eigenvalues(self, x, p):
        return np.zeros(0)


def _events_run(values, **changes):
    event = continuation.Event("f", values, tol=1e-8, near_miss=0.05)
    s = continuation.Settings(**{"ds": 0.05, "ds_max": 0.2, "direction": 1, "p_max": 1.0, **changes})
    result = continuation.pseudo_arclength(Line(), np.zeros(1), 0.0, s, events=[event], quiet=True)
    return result, event


def test_two_crossings_within_one_step_are_located_in_the_order_met():
    """f_a = 0.305 - x and f_b = 0.3 - x change sign in the same step (0.005 apart, the step aimed at the first
    one by its prediction is longer): both are located to 1e-8 and listed b first, the order along the path (not
    the order of their labels)."""
    result, event = _events_run(lambda x, p: {"a": 0.305 - x[0], "b": 0.3 - x[0]})
    steps = {found.index for found in result.located}
    assert len(steps) == 1  # one step holds both crossings
    assert [found.label for found in result.located] == ["b", "a"] == [found.label for found in event.found]
    for found, where in zip(result.located, (0.3, 0.305)):
        assert found.kind == "crossing" and not found.turned
        assert abs(found.p - where) < 1e-8 and abs(found.value) < 1e-8


def test_a_near_miss_is_located_at_its_minimum():
    """f = (x - 0.5)^2 + 0.01 dips to 4% of its largest magnitude without a sign change: a near miss, located at
    the minimum x = 0.5 (to the minimiser's 1e-6)."""
    result, _ = _events_run(lambda x, p: {"f": (x[0] - 0.5) ** 2 + 0.01})
    (found,) = result.located
    assert found.kind == "near miss"
    assert abs(found.p - 0.5) < 1e-5 and found.value == pytest.approx(0.01, abs=1e-9)


def test_a_jump_is_refused_until_the_steps_are_too_small_to_resolve_it():
    """f = sign(0.4 - x) changes sign without passing zero (two sheets of an imperfect bifurcation look like
    this): steps across it are refused and halved, and once halving would go below ds_min the jump is accepted
    and reported as one, where f changes sign."""
    result, _ = _events_run(lambda x, p: {"f": 1.0 if x[0] < 0.4 else -1.0}, ds_min=1e-3)
    (found,) = result.located
    assert found.kind == "jump" and abs(found.value) == 1.0
    assert abs(found.p - 0.4) < 1e-3 and result.rejected > 0


def test_replay_reads_a_longer_branch_as_a_run_with_other_stops(tmp_path):
    """A saved branch read with a stricter stop (max steps, the parameter range, a stop rule) is, point for
    point, the run with that stop; a relaxed stop gives None (the run would go further)."""
    long = continuation.Settings(ds=0.05, ds_max=0.2, direction=1, p_min=-1.01, max_steps=40)
    saved = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, long, quiet=True,
                                          branch=Branch(tmp_path / "fold", parameter="P"))
    branch = Branch.load(tmp_path / "fold")
    assert branch.parameters["status"] == saved.status == "left parameter range"
    for changes, stop in (({"max_steps": 6}, None), ({"p_max": -0.4}, None), ({}, lambda pt: pt.data["a"] > 0.5)):
        s = continuation.Settings(**{**long.__dict__, **changes})
        fresh = continuation.pseudo_arclength(Fold(), np.array([-1.0]), -1.0, s, stop=stop, quiet=True)
        read = continuation.replay(branch, s, stop)
        assert read.status == fresh.status and len(read.branch) == len(fresh.branch) < len(branch)
        assert np.array_equal(read.branch.column("p"), fresh.branch.column("p"))
        assert np.array_equal(read.branch.state(-1), fresh.branch.state(-1))
        with pytest.raises(InputError, match="cannot grow"):
            read.branch.append(0.0, np.zeros(1), {})
    assert continuation.replay(branch, continuation.Settings(**{**long.__dict__, "max_steps": 100,
                                                                "p_min": -2.0, "p_max": 3.0})) is None


def test_damped_newton_solves_a_small_system_and_steps_back_from_an_inadmissible_region():
    """x^2 + y^2 = 2, x = y from (3, 0.5): the root (1, 1) to the step tolerance; a residual that refuses x > 2.5
    (InputError, as a scene outside its range) makes the line search step back, and still converges; a system
    without a root near the start is a ConvergenceError."""

    def circle(X, fence=math.inf):
        if np.any(X[:, 0] > fence):
            raise InputError("outside")
        return np.stack([X[:, 0] ** 2 + X[:, 1] ** 2 - 2.0, X[:, 0] - X[:, 1]], axis=1)

    refused = []

    def fenced(X):
        try:
            return circle(X, 2.5)
        except InputError:
            refused.append(X)
            raise

    for residual, start in ((circle, (3.0, 0.5)), (fenced, (0.1, 0.3))):   # from (0.1, 0.3) a full step: x > 2.5
        x = continuation.damped_newton(residual, start, (1.0, 1.0), 1e-12, 1e-14)
        assert np.allclose(x, (1.0, 1.0), atol=1e-10)
    assert refused
    with pytest.raises(ConvergenceError):
        continuation.damped_newton(lambda X: np.stack([X[:, 0] ** 2 + 1.0, X[:, 1]], axis=1), (1.0, 0.0), (1.0, 1.0),
                                   1e-12, 1e-14, maxiter=20)


def test_the_package_exports_what_it_lists():
    """Every name of `continuation.__all__` is importable from the package, and the engine's settings are one class."""
    from reproduction.continuation import arclength, natural_stepping, settings

    assert all(hasattr(continuation, name) for name in continuation.__all__)
    assert continuation.Settings is settings.Settings is arclength.Settings is natural_stepping.Settings
