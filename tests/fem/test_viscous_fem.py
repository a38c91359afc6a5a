"""The viscoelastic axisymmetric FE model (reproduction.fem.axisymmetric.viscous, viscous_history) against the radial
history (reproduction.physics.history): the local update, the energy, a ramp and a creep, the snap-through."""

import numpy as np
import pytest
from scipy.optimize import brentq

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

from reproduction.errors import InputError  # noqa: E402
from reproduction.fem.axisymmetric import viscous_history  # noqa: E402
from reproduction.fem.axisymmetric.mesh import Density  # noqa: E402
from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions  # noqa: E402
from reproduction.fem.axisymmetric.problem import BalloonProblem, ramp  # noqa: E402
from reproduction.fem.axisymmetric.viscous import IDENTITY, ViscousBalloonModel, relax  # noqa: E402
from reproduction.physics import history, radial, viscous  # noqa: E402
from reproduction.scene import Geometry, Loading, Material  # noqa: E402

GEOMETRY = Geometry(td=0.9, te=0.95)
MATERIAL = Material(mu_ratio=1.0, Gd=50.0, Ge=50.0)
MODEL = viscous.Viscoelastic(de=[(2.0, 1.0)], coating=[(1.0, 5.0)])
SMALL = Density(arc=32, per_thickness=20.0)
RAMP = [[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]]  # P̄ ramped in 0.5 s at V̄ = 0.05, then held (creep)


def _radial_step(lam, h, tau, G):
    """ξ after one backward-Euler step of the radial law from ξ = 1 (docs/viscoelastic.md, eq. V-evolution)."""
    def g(s):
        le = lam / np.exp(s)
        return s - h * (le**2 - le**-4) / (1 - (2 * le**2 + le**-4 - 3) / G) / (6 * tau)
    return np.exp(brentq(g, 0.0, np.log(lam), xtol=1e-15))


def _equal_biaxial(lam, angle=0.0):
    """F components (rr, rz, zr, zz, hoop) of the spherical state with the radial direction at `angle` in the
    meridian plane."""
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    Fp = rot @ np.diag([lam**-2, lam]) @ rot.T
    return np.array([[*Fp.ravel(), lam]])


def test_local_update_is_the_radial_backward_euler_step():
    lam, h, tau, G = 1.6, 0.3, 1.0, 50.0
    for angle in (0.0, 0.7):
        new, flow = relax(_equal_biaxial(lam, angle), IDENTITY[None], h, tau, G)
        xi = _radial_step(lam, h, tau, G)
        C = np.array([[new[0, 0], new[0, 1]], [new[0, 1], new[0, 2]]])
        assert np.allclose(np.linalg.eigvalsh(C), [xi**-2, xi**4], rtol=1e-12)
        assert new[0, 3] == pytest.approx(xi**-2, rel=1e-12)
        assert np.linalg.det(C) * new[0, 3] == pytest.approx(1.0, abs=1e-12)  # det F_v = 1
        assert np.allclose(flow, np.log(xi) * np.array([[-2.0, 1.0, 1.0]]), atol=1e-12)  # s = ln ξ, D_v's shape
    # a step much longer than tau relaxes the branch (b_e -> J^(2/3) I), a very short one leaves the state
    F = np.array([[1.1, 0.2, -0.1, 0.9, 1.05]])
    relaxed, _ = relax(F, IDENTITY[None], 1e9, tau, G)
    Fp = F[0, :4].reshape(2, 2)
    J = np.linalg.det(Fp) * F[0, 4]
    C_inv = np.linalg.inv(Fp.T @ Fp) * J ** (2 / 3)
    assert np.allclose(relaxed[0, [0, 1, 2]], C_inv.ravel()[[0, 1, 3]], atol=1e-7)
    assert np.allclose(relax(F, IDENTITY[None], 1e-12, tau, G)[0], IDENTITY, atol=1e-11)


def test_unrelaxed_branches_add_their_moduli_to_the_energy():
    """With C_v = I a DE monolayer with a branch mu_1 = 2 stores 3 times the energy of the elastic model."""
    geometry, material = Geometry(td=0.9, te=1.0), Material(Gd=50.0)
    options = ModelOptions(mesh=SMALL, electric=False)
    visco = ViscousBalloonModel(geometry, material, viscous.Viscoelastic(de=[(2.0, 1.0)]), options)
    elastic = BalloonModel(geometry, material, options)
    problem = BalloonProblem(elastic, "P", track=0)
    ramp(problem, "P", 0.05)
    visco.set_state(elastic.get_state())
    assert visco.energy() == pytest.approx(3.0 * (elastic.energy() + 0.05 * elastic.cavity_volume()), rel=1e-12)


def _elastic_error(P, V, options):
    """|λ_FE - λ_radial| of the elastic bilayer at (P̄, V̄): the mesh's (and K/mu's) error at that stretch."""
    model = BalloonModel(GEOMETRY, MATERIAL, options)
    problem = BalloonProblem(model, "P", track=0)
    ramp(problem, "V", V)
    ramp(problem, "P", P)
    return abs(model.mean_inner_stretch() - float(radial.equilibria(P, V, GEOMETRY, MATERIAL)[0]))


def test_ramp_and_creep_follow_the_radial_history():
    """The FE λ_i(t) on the spherical path agrees with the radial history within the mesh's own error (the elastic
    discrepancy of the same mesh at the stretch reached), the dissipation within the time step's error."""
    points = history.load_history(RAMP)
    loading = Loading(control="P", V=0.05)
    ref = history.integrate(GEOMETRY, MATERIAL, MODEL, loading, points, tol=1e-7, n=8)  # error 3e-8
    fe = viscous_history.integrate(GEOMETRY, MATERIAL, MODEL, loading, points, tol=1e-4, mesh=SMALL)
    assert fe.t[-1] == pytest.approx(2.0) and not fe.events
    assert np.any(np.isclose(fe.t, 0.5, rtol=0, atol=1e-12))  # the step lands on the corner
    error = np.abs(fe.lambda_i - np.interp(fe.t, ref.t, ref.lambda_i))
    mesh_error = _elastic_error(0.055, 0.05, ModelOptions(mesh=SMALL))  # λ_i = 1.059, the history's largest
    assert 1e-6 < mesh_error < 1e-4
    assert error.max() < 1.5 * mesh_error + 1e-5
    assert np.all(np.diff(fe.dissipated) >= 0.0)
    assert fe.dissipated[-1] == pytest.approx(ref.dissipated[-1], rel=0.02)


def test_unsupported_controls_and_tolerances_raise_one_line():
    points = history.load_history(RAMP)
    with pytest.raises(InputError, match="control 'P' or 'V'"):
        viscous_history.integrate(GEOMETRY, MATERIAL, MODEL, Loading(control="volume"), points, mesh=SMALL)
    with pytest.raises(InputError, match="tolerance"):
        viscous_history.integrate(GEOMETRY, MATERIAL, MODEL, Loading(control="P"), points, tol=0.5, mesh=SMALL)


def test_history_ask_dispatches_to_the_finite_elements():
    from reproduction.pipeline import history as history_ask
    from reproduction.pipeline import report
    from reproduction.scene import Scene

    text = """
name = "creep-fem"
asks = ["history"]
[geometry]
td = 0.9
te = 0.95
[material]
Gd = 50.0
Ge = 50.0
[material.viscous]
branches = [{mu = 2.0, tau = 1.0}]
tol = 1e-3
solver = "fem"
[loading]
control = "P"
V = 0.05
history = [[0.0, 0.0], [0.2, 0.05]]
[fem]
mesh = "coarse"
"""
    scene = Scene.from_toml(text)
    assert Scene.from_toml(scene.to_toml()) == scene
    answer = history_ask.history_answer(scene)
    assert answer["solver"] == "fem" and answer["mesh"] == "coarse" and answer["dofs"] > 1000
    assert set(answer["series"]) >= {"t", "lambda_i", "lambda_o", "P", "V", "dissipated", "eigenvalue_0"}
    radial_answer = history_ask.history_answer(Scene.from_toml(text.replace('solver = "fem"', "")))
    assert answer["final"]["lambda_i"] == pytest.approx(radial_answer["final"]["lambda_i"], abs=1e-4)
    assert answer["final"]["eigenvalue_0"] > 0.0  # stable under the held pressure
    rows = report.tables({"history": answer})["history"]
    assert len(rows) == len(answer["series"]["t"]) and rows[-1]["t"] == pytest.approx(0.2)
    with pytest.raises(InputError, match="solver"):
        Scene.from_toml(text.replace('solver = "fem"', 'solver = "fe"'))


@pytest.mark.slow
def test_creep_into_the_snap_through_meets_the_radial_fold_time():
    """A pressure held between the relaxed and the instantaneous maxima: the FE balloon creeps to the snap-through
    at the radial history's time (the fold of the instantaneous equilibrium, where the impedance method's m = 0
    function vanishes), the m = 0 eigenvalue of the instantaneous tangent falling to zero on the way, while the
    modes m = 2, 3 stay stable, as the impedance method finds on the radial history."""
    loading = Loading(control="P", V=0.0)
    relaxed = radial.pressure_limit_points(0.0, GEOMETRY, MATERIAL)[0].P
    glassy = radial.pressure_limit_points(0.0, GEOMETRY, MODEL.summed(MATERIAL))[0].P * MODEL.scale
    held = relaxed + 0.3 * (glassy - relaxed)
    points = history.load_history([[0.0, 0.0], [0.01, held], [100.0, held]])
    ref = history.integrate(GEOMETRY, MATERIAL, MODEL, loading, points, tol=1e-7, n=10,
                            bifurcation=history.bifurcation_watch([2, 3]))
    assert [e.kind for e in ref.events] == ["snap-through"]  # no bifurcation of m = 2, 3 before it
    fe = viscous_history.integrate(GEOMETRY, MATERIAL, MODEL, loading, points, tol=1e-4, mesh=SMALL, modes=[0, 2, 3])
    assert [e.kind for e in fe.events] == ["snap-through"]
    assert fe.events[0].t == pytest.approx(ref.events[0].t, rel=5e-3)  # measured 1.4e-3 on this mesh
    first = fe.eigenvalues[0][0]
    assert fe.eigenvalues[0][-1] < 1e-3 * first
    assert np.all(fe.eigenvalues[2] > 0.0) and np.all(fe.eigenvalues[3] > 0.0)


@pytest.mark.slow
def test_creep_under_a_held_voltage_meets_the_delayed_bifurcation():
    """A voltage held between the relaxed and the instantaneous maxima (DE branch only): the radial history's
    impedance watch finds m = 2, then m = 3 (then m = 1) bifurcating just before the instantaneous fold; the FE
    history stops where the m = 3 eigenvalue of the instantaneous tangent reaches zero, m = 0 staying positive, at
    the radial time to the small mesh's error."""
    model = viscous.Viscoelastic(de=[(2.0, 1.0)])
    low = radial.voltage_limit_points(0.0, GEOMETRY, MATERIAL)[0].V
    high = radial.voltage_limit_points(0.0, GEOMETRY, model.summed(MATERIAL))[0].V * np.sqrt(model.scale)
    held = low + 0.3 * (high - low)
    points = history.load_history([[0.0, 0.0], [0.01, held], [50.0, held]])
    loading = Loading(control="V", P=0.0)
    ref = history.integrate(GEOMETRY, MATERIAL, model, loading, points, n=6, tol=1e-5,
                            bifurcation=history.bifurcation_watch([1, 2, 3]))
    found = {e.m: e.t for e in ref.events if e.kind == "bifurcation"}
    assert set(found) == {1, 2, 3} and found[2] < found[3] < found[1] < ref.events[-1].t
    fe = viscous_history.integrate(GEOMETRY, MATERIAL, model, loading, points, tol=1e-4, mesh=SMALL, modes=[0, 1, 2, 3])
    kinds = [(e.kind, e.m) for e in fe.events]
    assert kinds[-2:] == [("bifurcation", 3), ("no equilibrium", None)]
    assert fe.events[-2].t == pytest.approx(found[3], rel=1e-2)  # measured -0.40% on this mesh
    fallen = {m: fe.eigenvalues[m][-1] / fe.eigenvalues[m][0] for m in (0, 3)}
    assert fallen[3] < 1e-3 and fallen[0] > 1e-2  # measured 3.6e-4 and 3.4e-2: m = 3 first, the fold close by
