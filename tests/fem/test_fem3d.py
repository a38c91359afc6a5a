"""The 3D shell model: mesh, energy, rigid motions, fundamental state, (2m+1)-fold detection, MPI.

The detection reads nothing from the impedance method; the tests compare afterwards.  The default suite runs
the DE monolayer t^e = 1 on the coarse 3D mesh (75 s of CPU on one rank) and the checks that need no
path on a small mesh; the bilayers and the mesh convergence are `slow` (benchmarks/bench_fem3d.py has them all).
"""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
pytestmark = pytest.mark.fem

import dolfinx.fem.petsc  # noqa: E402
import ufl  # noqa: E402

from reproduction import pipeline  # noqa: E402
from reproduction.errors import InputError  # noqa: E402
from reproduction.fem import compat  # noqa: E402
from reproduction.fem.axisymmetric.mesh import DE, ELASTIC, INNER, INTERFACE, OUTER  # noqa: E402
from reproduction.fem.shell import detect as detect3d  # noqa: E402
from reproduction.fem.shell.mesh import Density3D, build_mesh3d, positively_oriented, prism_tetrahedra  # noqa: E402
from reproduction.fem.shell.model import Model3DOptions, ShellModel  # noqa: E402
from reproduction.physics import radial  # noqa: E402
from reproduction.scene import FemSettings, Geometry, Loading, Material, Scene  # noqa: E402
from reproduction.store import Store, plain  # noqa: E402
from reproduction.studies import which_branch as branches3d  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MAT = Material(mu_ratio=10.0)
#: a small mesh for the checks that need no accuracy (the MPI comparison, the energy identities)
SMALL = Density3D(size=0.35, per_thickness=20.0)


def scene3d(te: float, mesh="coarse", **fem) -> Scene:
    return Scene(Geometry(0.9, te), MAT, Loading(control="P", V=0.3, side="compression"), asks=("fem",),
                 fem=FemSettings(model="3d", mesh=mesh, **fem))


def loaded(model, V=0.3, P=0.0):
    """The model's equilibrium at (P, V), one Newton solve of the continuation's from rest (3 iterations on the
    small bilayer at V̄ = 0.3, P̄ = -0.3; ramping V̄ first reaches the same state to 1e-9)."""
    from reproduction import continuation
    from reproduction.fem.shell.problem import ShellProblem

    problem = ShellProblem(model, "P", nev=6)  # the eigen-solver is built only when a test asks for it
    model.set_loads(V=V)
    problem.load(continuation.newton(problem, problem.state(), P, continuation.Settings()).x, P)
    return problem


# --- mesh -------------------------------------------------------------------------------------------------
def test_prism_split_is_conforming():
    """Every interior face of the tetrahedra of stacked prisms is shared by two of them, and the only faces used
    once are the inner and outer triangles (no gap along a split quadrilateral)."""
    points = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    triangles = np.array([[a, b, c] for a in (0, 1) for b in (2, 3) for c in (4, 5)])  # an octahedron
    radii = np.array([0.8, 0.9, 1.0])
    x = np.concatenate([r * points for r in radii])
    tets = positively_oriented(x, prism_tetrahedra(triangles, len(points), len(radii) - 1))
    a, b, c, d = (x[tets[:, k]] for k in range(4))
    assert np.all(np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) > 0)
    faces = {}
    for t in tets:
        for f in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
            key = tuple(sorted(t[list(f)]))
            faces[key] = faces.get(key, 0) + 1
    once = {f for f, n in faces.items() if n == 1}
    surfaces = {tuple(sorted(t + level * len(points))) for t in triangles for level in (0, len(radii) - 1)}
    assert once == surfaces and set(faces.values()) <= {1, 2}


def test_shell_mesh_tags_radii_and_volume():
    g = Geometry(0.9, 0.9)
    msh, cells, facets = build_mesh3d(g, "coarse")
    assert set(np.unique(cells.values)) == {DE, ELASTIC}
    assert set(np.unique(facets.values)) == {INNER, INTERFACE, OUTER}
    x = msh.geometry.x
    R = np.linalg.norm(x, axis=1)
    msh.topology.create_connectivity(2, 3)
    for tag, radius in ((INNER, g.R_i), (INTERFACE, g.R_m), (OUTER, 1.0)):
        V = compat.function_space(msh, compat.scalar_element(msh, 2))  # its dofs are the geometry's nodes
        nodes = dolfinx.fem.locate_dofs_topological(V, 2, facets.find(tag))
        on = np.linalg.norm(V.tabulate_dof_coordinates()[nodes], axis=1)
        assert np.allclose(on, radius, rtol=0, atol=1e-12)
    assert R.min() == pytest.approx(g.R_i) and R.max() == pytest.approx(1.0)
    # curved cells: the wall's volume to 1e-4; straight ones miss it by a percent (a polyhedral wall)
    exact = 4 / 3 * math.pi * (1 - g.R_i**3)
    for curved, tol in ((True, 1e-4), (False, None)):
        m, _, _ = build_mesh3d(g, Density3D(0.2, 20.0, curved=curved))
        volume = dolfinx.fem.assemble_scalar(dolfinx.fem.form(1.0 * ufl.dx(domain=m)))
        if tol:
            assert abs(volume / exact - 1) < tol
        else:
            assert abs(volume / exact - 1) > 1e-2


def test_unknown_3d_mesh_and_wrong_model_are_input_errors():
    with pytest.raises(InputError, match="unknown 3D mesh"):
        Model3DOptions(mesh="fine")
    with pytest.raises(InputError, match="3D detection runs the 3D model"):
        detect3d.detect(scene3d(1.0).replace(fem={"model": "axisymmetric"}), "compression")
    with pytest.raises(InputError, match="only inflates"):
        detect3d.detect(scene3d(1.0).replace(loading={"control": "V", "P": 0.0, "V": 0.0}), "compression")


# --- energy and rigid motions --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_bilayer():
    """The bilayer t^e = 0.9 on the small mesh at V̄ = 0.3, P̄ = -0.3 (model, problem)."""
    model = ShellModel(Geometry(0.9, 0.9), MAT, Model3DOptions(mesh=SMALL))
    return model, loaded(model, V=0.3, P=-0.3)


def test_pressure_potential_gives_the_follower_traction(small_bilayer):
    """d(-P V_cav)/du is the virtual work of the follower pressure, P int J F^-T N . v dS, at any state."""
    model, _ = small_bilayer
    saved = model.get_state()
    rng = np.random.default_rng(1)
    model.w.x.array[:] += 1e-3 * rng.standard_normal(model.w.x.array.size)  # a non-symmetric state
    u = ufl.split(model.w)[0]
    v = ufl.split(ufl.TestFunction(model.W))[0]
    F = ufl.Identity(3) + ufl.grad(u)
    follower = compat.form(model.P * ufl.dot(ufl.det(F) * ufl.inv(F).T * ufl.FacetNormal(model.msh), v)
                           * model.ds(INNER))
    potential = compat.form(ufl.derivative(-model.P * model.cavity_volume_form, model.w, ufl.TestFunction(model.W)))
    a, b = (dolfinx.fem.petsc.assemble_vector(f) for f in (follower, potential))
    a.axpy(-1.0, b)
    model.set_state(saved)
    assert b.norm() > 1e-3 and a.norm() < 1e-12 * b.norm()


def test_rigid_motions_are_null_vectors_at_an_equilibrium(small_bilayer):
    """The three translations and the three rotations about the current configuration: K t = 0 without the pins
    (the rotations to the Newton tolerance), while the pinned tangent has none."""
    model, problem = small_bilayer
    eig = problem.eigen
    eig.assemble()
    scale = eig.K.norm()
    for t in model.rigid_vectors():
        Kt = eig.K.createVecLeft()
        eig.K.mult(t, Kt)
        assert Kt.norm() < 1e-8 * scale * t.norm()


def test_fundamental_state_agrees_with_the_radial_solution(small_bilayer):
    """lambda_i at P̄ = -0.3, V̄ = 0.3 and the field in the DE layer against the radially symmetric solution; no
    field in the coating (phi = V there)."""
    model, problem = small_bilayer
    g = model.geometry
    ref = radial.state_at_stretch(radial.equilibria(-0.3, 0.3, g, MAT)[0], 0.3, g, MAT)
    lo, hi = model.inner_stretches()
    assert model.mean_inner_stretch() == pytest.approx(ref.lambda_i, abs=2e-4)
    # every node of the inner surface, once the pins' translation is taken off (measured 0.97088-0.97103 against
    # 0.97100 on the small mesh): a radially symmetric state
    assert abs(lo - ref.lambda_i) < 3e-4 and abs(hi - ref.lambda_i) < 3e-4
    # the true field |E| = |F^-T E_L| at the cell midpoints of the DE layer, against E(R) of the radial solution
    space = compat.function_space(model.msh, compat.scalar_element(model.msh, 0, "DG"))
    phi = ufl.split(model.w)[model._field_index["phi"]]
    X = ufl.SpatialCoordinate(model.msh)
    from reproduction.fem import constitutive

    E_L = constitutive.radial_field(X, model.V) - ufl.grad(phi)
    F = ufl.Identity(3) + ufl.grad(ufl.split(model.w)[0])
    field = dolfinx.fem.Function(space)
    field.interpolate(compat.expression(ufl.sqrt(ufl.dot(ufl.inv(F).T * E_L, ufl.inv(F).T * E_L)), space))
    radius = dolfinx.fem.Function(space)
    radius.interpolate(compat.expression(ufl.sqrt(ufl.dot(X, X)), space))
    de = model.cell_tags.indices[model.cell_tags.values == DE]
    exact = np.array([ref.true_field(R) for R in radius.x.array[de]])
    # cell by cell the small mesh scatters the field by a few percent either way (3.5% in the worst cell, 3.1% in
    # the median of |ratio - 1|, seen with dolfinx 0.5 and 0.9), without bias (median ratio 1 + 7e-4)
    ratio = field.x.array[de] / exact
    assert np.max(np.abs(ratio - 1)) < 0.05
    assert abs(np.median(ratio) - 1) < 2e-3
    phi_dofs = model.field_dofs("phi")
    elastic_nodes = dolfinx.fem.locate_dofs_topological(model.W.sub(model._field_index["phi"]), 3,
                                                        model.cell_tags.find(ELASTIC))
    assert np.all(model.w.x.array[elastic_nodes] == 0.0) and phi_dofs.size > elastic_nodes.size


def _inner_face_modes(problem, P: float) -> list[tuple[float, float, float]]:
    """(eigenvalue, purity of its degree, max |u| on the inner face) of the problem's lowest `nev` pairs at its
    current state, each mode scaled to a unit RMS u_R on the outer surface."""
    model = problem.model
    inner = model.owned_surface_nodes(INNER)
    out = []
    for q in problem.spectrum(problem.state(), P).pairs:
        values = np.zeros(model.n_local)
        values[: model.n_owned] = q.vector
        out.append((q.value, q.purity, float(np.linalg.norm(model.displacement(values)[inner], axis=1).max())))
    return out


def test_the_mixed_form_has_no_spurious_modes_of_the_inner_face(small_bilayer):
    """At P̄ = -0.54 the hydrostatic pre-stress at the DE layer's inner face is about 0.5 mu^d.  With the P1
    pressure alone a mode of that face (impure in degree, large there: measured purity 0.52, max |u| 10.1 against
    2.0-2.6 for the global modes) comes among the lowest, and on the coarse mesh five such modes are unstable,
    which neither the impedance method nor the axisymmetric model has (docs/fem3d.md); the pointwise share
    K_pw = 10 mu of the volume penalty removes them and leaves the global modes (degree 2: 6.54 against 6.50)."""
    from reproduction import continuation
    from reproduction.fem.shell.problem import ShellProblem

    P = -0.54
    model, _ = small_bilayer  # the default pointwise share, at V̄ = 0.3
    saved, loads = model.get_state(), model.loads
    try:
        problem = ShellProblem(model, "P", nev=8)
        problem.load(continuation.newton(problem, saved, P, continuation.Settings()).x, P)
        kept = _inner_face_modes(problem, P)
        # K_pw = 0 on the same mesh, Newton from the state just found (the two forms' equilibria differ by the
        # discretisation only: the same eigenvalues to 1e-9 as when ramped from rest)
        bare = ShellModel(Geometry(0.9, 0.9), MAT, Model3DOptions(mesh=SMALL, kappa_pointwise=0.0))
        bare.set_loads(V=0.3)
        other = ShellProblem(bare, "P", nev=8)
        other.load(continuation.newton(other, problem.state(), P, continuation.Settings()).x, P)
        spurious = _inner_face_modes(other, P)
    finally:
        model.set_state(saved)
        model.set_loads(**loads)
    assert any(purity < 0.8 and size > 5 for _, purity, size in spurious)
    assert all(purity > 0.95 and size < 4 for _, purity, size in kept)
    assert kept[0][0] == pytest.approx(spurious[0][0], rel=0.02)  # the degree-2 cluster: 6.54 and 6.50


def test_iterative_solver_agrees_with_the_direct_one(small_bilayer):
    """fem.solver = "iterative" (GMRES, Schur field split, GAMG on the displacement block with the rigid motions
    as its near-null space) solves the tangent at a loaded state as MUMPS does, to its tolerance."""
    from reproduction.fem.shell import linear as linear3d
    from reproduction.fem.shell.problem import ShellProblem

    model, problem = small_bilayer
    x, p = problem.state(), problem.p
    rhs = problem.dF_dp(x, p)
    direct = problem.jacobian(x, p)([rhs])[0]
    iterative = ShellProblem(model, "P", solver="iterative")
    solved = iterative.jacobian(x, p)([rhs])[0]
    its = iterative.newton.ksp.getIterationNumber()
    assert 0 < its < linear3d.ITERATIVE_MAX_IT  # measured 494 (269 before K_pw)
    error = math.sqrt(model.comm.allreduce(float(np.dot(solved - direct, solved - direct))))
    size = math.sqrt(model.comm.allreduce(float(np.dot(direct, direct))))
    # GMRES stops at the relative (preconditioned) residual ITERATIVE_RTOL = 1e-8; the error it leaves is the
    # conditioning's: measured 7.7e-6 relative on Debian 12 and 1.5e-5 on Debian 13 with K_pw (model3d)
    assert error < 1e4 * linear3d.ITERATIVE_RTOL * size


def test_iterative_solver_factorises_the_block_of_the_potential_and_pressures(small_bilayer):
    """At rest the voltage's right-hand side dR/dV̄ lives in the potential's rows alone (the coupling to the
    displacement is of order V̄), so the field split with its Schur block of the potential and pressures
    factorised solves it in one or two GMRES iterations; with GAMG on that block, as first built, it took 144 on
    the coarse mesh and more than 400 on twice its DOFs (docs/fem3d.md)."""
    from reproduction.fem.shell.problem import ShellProblem

    model, _ = small_bilayer
    saved, loads = model.get_state(), model.loads
    try:
        problem = ShellProblem(model, "V", solver="iterative")
        model.set_loads(P=0.0)
        rest = np.zeros_like(saved)
        rhs = problem.dF_dp(rest, 0.0)
        problem.jacobian(rest, 0.0)([rhs])
        assert 1 <= problem.newton.ksp.getIterationNumber() <= 2
    finally:
        model.set_state(saved)
        model.set_loads(**loads)


def test_xdmf_of_the_shell_has_displacement_potential_and_layers(small_bilayer, tmp_path):
    """The shared XDMF writer on the quadratic 3D mesh: P2 fields on its own nodes, no in-plane stretches."""
    from reproduction.fem.fields import write_states

    model, _ = small_bilayer
    path = write_states(model, str(tmp_path / "shell.xdmf"), [("equilibrium", model.get_state())],
                        modes=[("state as a mode", model.get_state())], degree=2)
    text = open(path).read()
    for name in ("u", "phi", "layer", "mode"):
        assert f'Name="{name}"' in text
    assert "stretch" not in text and (tmp_path / "shell.h5").stat().st_size > 0


# --- detection --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def monolayer():
    return detect3d.detect(scene3d(1.0), "compression", log=lambda msg: None)


def test_monolayer_crossing_is_elevenfold_m5_within_3_percent(monolayer):
    out = monolayer
    assert out["status"] == "bifurcation found"
    first = out["first"]
    ref = pipeline.critical_of(scene3d(1.0).replace(asks=("stability",)), "compression")
    assert first["m"] == ref["m"] == 5
    assert first["multiplicity"] == 11 and first["rank"] == 11 and first["purity"] > 0.95
    assert abs(first["P"] / ref["P"] - 1) < 0.03
    assert first["split"] < 0.01  # the discretisation splits the elevenfold crossing by less than 1% in P̄
    # the branch up to there is the radially symmetric one: P̄(lambda_bar) of the radial solution
    g = Geometry(0.9, 1.0)
    for point in out["points"]:
        assert point["P"] == pytest.approx(radial.pressure(point["lambda_bar"], 0.3, g, MAT), abs=5e-4)


@pytest.mark.mpi
@pytest.mark.slow
@pytest.mark.skipif(shutil.which("mpirun") is None, reason="needs mpirun")
def test_same_answer_under_mpirun_with_two_ranks():
    """The detection on the coarse mesh under mpirun -n 1 and -n 2: the same crossing.  (Not on the small mesh,
    size 0.35: there the corrector's steps shrink without end within 0.5% of the crossing.)"""
    code = ("import json; from mpi4py import MPI; from reproduction.fem import detect3d; "
            "from reproduction.store import plain; from tests.fem.test_fem3d import scene3d; "
            "out = detect3d.detect(scene3d(1.0), 'compression', log=lambda m: None); "
            "out.pop('points'); MPI.COMM_WORLD.rank == 0 and print(json.dumps(plain(out)))")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    answers = {}
    for n in (1, 2):
        done = subprocess.run(["mpirun", "-n", str(n), sys.executable, "-c", code], capture_output=True, text=True,
                              timeout=1200, env=env, cwd=os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
        assert done.returncode == 0, done.stderr[-2000:]
        lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
        assert len(lines) == 1  # one answer, from rank 0
        answers[n] = json.loads(lines[0])
    one, two = answers[1], answers[2]
    assert two["ranks"] == 2 and two["dofs"] == one["dofs"]
    assert two["first"]["m"] == one["first"]["m"] and two["first"]["multiplicity"] == one["first"]["multiplicity"]
    assert two["first"]["P"] == pytest.approx(one["first"]["P"], rel=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("te, m", [(0.9, 4), (0.95, 5)])
def test_bilayer_crossings(te, m):
    out = detect3d.detect(scene3d(te), "compression", log=lambda msg: None)
    first = out["first"]
    ref = pipeline.critical_of(scene3d(te).replace(asks=("stability",)), "compression")
    assert first["m"] == ref["m"] == m
    assert first["multiplicity"] == 2 * m + 1 and first["rank"] == 2 * m + 1
    assert abs(first["P"] / ref["P"] - 1) < 0.03


@pytest.mark.slow
def test_crossing_converges_with_the_mesh(monolayer):
    ref = pipeline.critical_of(scene3d(1.0).replace(asks=("stability",)), "compression")
    finer = detect3d.detect(scene3d(1.0, mesh="default"), "compression", log=lambda msg: None)
    assert finer["first"]["multiplicity"] == 11
    assert abs(finer["first"]["P"] - ref["P"]) < abs(monolayer["first"]["P"] - ref["P"])


@pytest.mark.slow
def test_every_imperfect_monolayer_ends_in_one_axisymmetric_dimple():
    """Which branch (docs/fem3d.md): the DE monolayer's meshes moved by delta = 1e-4 along each isotropy type of
    m = 5 and at random (three seeds), as the example scene asks it.  40-60 minutes on one rank."""
    scene = example_scene("which_branch_de_monolayer.toml", 1.0)
    (out,) = pipeline.which_branch_answer(scene, log=lambda msg: None).values()
    check_which_branch_of_the_monolayer(out)


def example_scene(name: str, te: float) -> Scene:
    """The example scene `name`, checked to be the balloon and mesh of `scene3d(te)`."""
    scene = Scene.load(str(ROOT / "examples" / name))
    parts = ("geometry", "material", "loading", "fem")
    assert scene.part(*parts) == scene3d(te).part(*parts)
    return scene


def assert_typed_paths_keep_their_type(typed: dict) -> None:
    """Each typed path keeps its type up to its limit point."""
    for name, path in typed.items():
        assert all(r["type"] == name for r in path["rows"][: path["limit"]["index"] + 1]), name


def assert_ends_in(path: dict, pattern: str, label) -> None:
    """The path's last point is of `pattern`, nearer it than a quarter of the way to the nearest other type."""
    end = path["rows"][-1]
    others = min(d for t, d in end["distances"].items() if t != pattern)
    assert end["type"] == pattern and end["type_distance"] < 0.25 * others, label


def check_which_branch_of_the_monolayer(out: dict) -> None:
    """What the study found (measured values in the comments, 2026-12-20), asserted on a computed answer."""
    P_c = out["detection"]["P"]
    assert out["m"] == 5 and sorted(out["typed"]) == ["D2^d", "D3^d", "D4^d", "D5^d", "O(2)^-"]
    paths = list(out["typed"].items()) + [(f"seed {k}", p) for k, p in enumerate(out["random"], 1)]
    for name, path in paths:
        rows, limit = path["rows"], path["limit"]
        assert 0 < limit["index"] < len(rows) - 1, name  # a limit point inside the path: subcritical
        assert 0.9 < limit["P"] / P_c < 0.97, name  # delta = 1e-4 lowers the snap load by 5.5-6.3%
        # past it every balloon, whatever its imperfection, ends in one dimple: the axisymmetric pattern
        # measured 8e-5 to 0.099; O(2)^- itself is 3.71 from its nearest other type (D5^d)
        assert_ends_in(path, "O(2)^-", name)
        # one unstable direction (-1.33 to -1.44) and the two near-zero modes of the dimple's place on the
        # sphere (within +-0.08: zero on a perfect sphere), the rest stiff (0.89 and above)
        lowest = [v for v, _ in path["stability_end"]["lowest"]]
        assert lowest[0] < -0.5 and max(abs(lowest[1]), abs(lowest[2])) < 0.15 and lowest[3] > 0.5, name
        # one dimple, not two antipodal ones: about half of the departure in odd degrees (measured 0.512 and
        # 0.513 for O(2)^- and seed 1, from 0.993 in the degree-5 imperfection), and what the path cost
        assert 0.4 < branches3d.odd_share(rows[-1]) < 0.6, name
        assert path["cost"]["factorisations"] >= len(rows) - 1 and path["cost"]["seconds"] > 0, name
    assert_typed_paths_keep_their_type(out["typed"])
    # the axisymmetric type is the most imperfection-sensitive: lowest limit load, lowest barrier at every load
    assert out["verdict"]["lowest_limit_load"] == "O(2)^-"
    by_limit = sorted(out["typed"], key=lambda t: abs(out["typed"][t]["limit"]["P"]))
    assert out["verdict"]["limit_below_threshold"] == by_limit
    barrier = out["barriers"]["barrier"]
    for k, value in enumerate(barrier["O(2)^-"]):
        assert 0 < value < min(b[k] for name, b in barrier.items() if name != "O(2)^-")
    assert out["verdict"]["most_taken"] == "O(2)^-" and set(out["verdict"]["taken"]) == {"O(2)^-"}
    # the axisymmetric model with the same imperfection: the same knock-down of its own threshold (measured
    # 0.9361 and 0.9369) and P̄/P̄_c at equal A within 0.011 (the coarse meshes' thresholds are 2.1% apart)
    axi = out["axisymmetric"]["O(2)^-"]
    assert axi["knockdown_3d"] == pytest.approx(axi["knockdown"], abs=0.005)
    assert np.allclose(axi["P_over_P_c_3d"], axi["P_over_P_c"], atol=0.02)


KEPT_TE09 = ROOT / "docs" / "data" / "which_branch_bilayer_te09"


class KeptPaths(Store):
    """A store whose 3D paths (kind `which-branch-path`) are the kept files of a study, read whatever code made
    them (their `code` field names it), so that their verdict is checked without the hours that made them; a path
    not kept is an error here, not a computation.  Everything else is computed and kept as by `Store`."""

    def get(self, kind, parts, label="", expect=None):
        if kind != "which-branch-path":
            return super().get(kind, parts, label, expect)
        # the file's name ends in a key of the parts and the code: the label finds it whatever the code
        folder = self.path(kind, parts, label).parent
        kept = [json.loads(f.read_text(encoding="utf-8")) for f in folder.glob(f"{label}-*.json")]
        kept = [item for item in kept if item["parts"] == plain(parts)]
        assert len(kept) == 1, f"{label}: {len(kept)} kept files for these parts"
        return True, kept[0]["value"]


def test_the_kept_bilayer_study_gives_its_verdict_from_the_kept_paths(tmp_path):
    """The t^e = 0.9 study (docs/fem3d.md, "The bilayers") from its kept paths (docs/data/which_branch_bilayer_te09,
    about six hours of 3D continuation): the verdict, the barriers and the axisymmetric model's paths with the same
    imperfection (about a minute) computed by this code, and every statement of the docs asserted on them."""
    shutil.copytree(KEPT_TE09, tmp_path / "which-branch-path")
    scene = example_scene("which_branch_bilayer_te09.toml", 0.9)
    (out,) = pipeline.which_branch_answer(scene, KeptPaths(tmp_path), log=lambda msg: None).values()
    assert len(out["random"]) == len(scene.which_branch.seeds) == 3
    check_which_branch_of_the_bilayer_te09(out)


@pytest.mark.slow
def test_every_imperfect_bilayer_te09_snaps_into_the_poles_in_pattern():
    """The t^e = 0.9 study computed again, as the example scene asks it (several hours on one rank: the kept
    paths took 48-88 minutes each beside another study, the O(2)- path 24 minutes with the later stall rule); the
    same statements as on the kept paths."""
    scene = example_scene("which_branch_bilayer_te09.toml", 0.9)
    (out,) = pipeline.which_branch_answer(scene, log=lambda msg: None).values()
    check_which_branch_of_the_bilayer_te09(out)


def check_which_branch_of_the_bilayer_te09(out: dict) -> None:
    """What the bilayer t^e = 0.9 study found (measured values in the comments, 2026-12-24), asserted on an
    answer.  The threshold is transcritical (m = 4): the two signs of a type are two shapes and two paths."""
    P_c, typed = out["detection"]["P"], out["typed"]
    assert out["m"] == 4 and out["detection"]["multiplicity"] == 9
    assert sorted(typed) == ["O(2)+", "O(2)-", "O+", "O-"] and len(out["random"]) >= 2
    assert_typed_paths_keep_their_type(typed)
    # the positive types (poles out, six bulges) pass the threshold and turn above it (measured 1.0368 and 1.0057
    # P̄_c), and past the turn no state is stable (13 and 7 unstable directions at the end)
    for name in ("O(2)+", "O+"):
        path = typed[name]
        assert 1 < path["limit"]["P"] / P_c < 1.06, name
        assert path["rows"][-1]["type"] == name and path["stability_end"]["n_unstable"] >= 5, name
    # the negative types and every random imperfection snap below it (0.934-0.948 P̄_c) and then settle on the
    # poles-in axisymmetric pattern O(2)- (distances 1e-4 to 0.14; O(2)- is 0.97 from the nearest other type, O(2)+)
    snapping = [typed["O(2)-"], typed["O-"]] + out["random"]
    for k, path in enumerate(snapping):
        assert 0.92 < path["limit"]["P"] / P_c < 0.96, k
        assert_ends_in(path, "O(2)-", k)
        assert 1 <= path["stability_end"]["n_unstable"] <= 2, k
    # O- and O(2)- have the lowest limits, 0.34% of P̄_c apart: within the 2.9% by which the coarse mesh splits the
    # crossing, so their order is not asserted; the random ones snap later than O- (0.9379 to 0.9482 against 0.9338)
    lowest = {"O(2)-", "O-"}
    assert out["detection"]["split"] > 0.02
    assert set(out["verdict"]["limit_below_threshold"]) == lowest and out["verdict"]["lowest_limit_load"] in lowest
    assert abs(typed["O-"]["limit"]["P"] - typed["O(2)-"]["limit"]["P"]) < 0.01 * abs(P_c)
    assert all(abs(p["limit"]["P"]) > min(abs(typed[t]["limit"]["P"]) for t in lowest) for p in out["random"])
    # the barriers: at every common load O(2)-'s and O-'s are below every random imperfection's; they cross (3.59e-5
    # against 4.11e-5 at 0.9 P̄_c, 6.84e-6 against 4.10e-6 near the limit).  Seed 3's saddle side turns again at
    # P̄ = -0.7334, before the common loads: it has no barrier there, and says why
    barrier = out["barriers"]["barrier"]
    seeds = {t: b for t, b in barrier.items() if t.startswith("seed") and not isinstance(b, str)}
    assert len(seeds) >= 2 and all("outside the path's monotone part" in b for b in barrier.values()
                                   if isinstance(b, str))
    for k in range(len(out["barriers"]["P"])):
        assert 0 < min(barrier[t][k] for t in lowest) and max(barrier[t][k] for t in lowest) < min(
            b[k] for b in seeds.values()), k
    assert out["verdict"]["most_taken"] == "O(2)-" and set(out["verdict"]["taken"]) == {"O(2)-"}
    # the axisymmetric model with the same imperfection, both signs of P_4: poles in, the knock-down of its own
    # threshold 0.9364 against 0.9372 in 3D and P̄/P̄_c at equal A within 0.015; poles out, the turn at 1.0349 of
    # its threshold against 1.0368, and within 0.030 past it (the axisymmetric path falls faster)
    axi = out["axisymmetric"]
    assert axi["O(2)-"]["knockdown_3d"] == pytest.approx(axi["O(2)-"]["knockdown"], abs=0.005)
    assert np.allclose(axi["O(2)-"]["P_over_P_c_3d"], axi["O(2)-"]["P_over_P_c"], atol=0.02)
    assert axi["O(2)+"]["knockdown_3d"] == pytest.approx(axi["O(2)+"]["knockdown"], abs=0.005)
    assert np.allclose(axi["O(2)+"]["P_over_P_c_3d"], axi["O(2)+"]["P_over_P_c"], atol=0.04)


def test_multiplicity_counts_the_zeros_within_the_window_not_the_sign_changes_of_the_bracket():
    """Nine eigenvalues linear in the load with zeros spread over 2.9% (the coarse bilayer's), a tenth 6% past the
    first: the multiplicity is 9 whether the bracket [a, b] holds 5 of the sign changes or all 9."""
    from types import SimpleNamespace

    zeros = -0.79625 * np.array([1, 1.0002, 1.002, 1.0025, 1.0115, 1.0144, 1.0206, 1.0218, 1.029, 1.061])

    def sample(P):
        values = np.sort(20.0 * (P - zeros))  # positive before each zero (P̄ < 0 decreasing), slope 20
        return detect3d.Sample(np.zeros(1), P, 0.0, 0.0, SimpleNamespace(values=values, n_unstable=0))

    a = sample(-0.79297)
    for b_load in (-0.80666, -0.8200):  # 5 and 9 sign changes inside the bracket
        b = sample(b_load)
        assert detect3d._crossing_together(a, b) == 9
