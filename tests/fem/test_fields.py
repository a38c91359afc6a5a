"""The fields for ParaView (`reproduction.studies.fields`, `reproduction.fem.fields`): `run
examples/postbuckling_coarse.toml --out DIR` writes `DIR/fields/`, read here with h5py and the XDMF's XML."""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from reproduction.cli import main

pytestmark = pytest.mark.fem
h5py = pytest.importorskip("h5py")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "postbuckling_coarse.toml"
XI = "{http://www.w3.org/2001/XInclude}include"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The out folder of the coarse post-buckling example."""
    pytest.importorskip("dolfinx")
    out = tmp_path_factory.mktemp("fields") / "run"
    assert main(["run", str(EXAMPLE), "--out", str(out), "--quiet"]) == 0
    return out


def series(path: Path) -> dict:
    """{field name: [(time, array)]} of a temporal XDMF file (dolfinx's or the revolved one), its grids' own
    geometries under "geometry" where they have one."""
    root = ET.parse(path).getroot()
    out: dict = {}

    def read(item) -> np.ndarray:
        if item.get("Format") == "XML":
            return np.array([float(item.text)])
        name, inside = item.text.strip().split(":")
        with h5py.File(path.parent / name, "r") as f:
            return np.array(f[inside])

    for collection in root.iter("Grid"):
        if collection.get("CollectionType") != "Temporal":
            continue
        for grid in collection.findall("Grid"):
            t = float(grid.find("Time").get("Value"))
            geometry = grid.find("Geometry")
            if geometry is not None:
                out.setdefault("geometry", []).append((t, read(geometry.find("DataItem"))))
            for attribute in grid.findall("Attribute"):
                out.setdefault(attribute.get("Name"), []).append((t, read(attribute.find("DataItem"))))
    return out


def branch_table(csv_path: str) -> list[dict]:
    with open(csv_path, encoding="utf-8") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def test_the_series_has_a_step_per_branch_point_with_every_field(run):
    out = run
    index = json.loads((out / "fields" / "fields.json").read_text())
    (entry,) = index["files"]["postbuckling"]["compression"]
    rows = branch_table(next((out / "store").rglob("*dA+1e-05*.csv")))
    assert entry["points"] == len(rows) and len(rows) > 5
    fields = series(out / "fields" / entry["series"])
    for name in ("u", "phi", "stretch_1", "stretch_2", "stretch_hoop", "load"):
        assert len(fields[name]) == len(rows), name
    # the branch turns at its limit point: the time is the point index and the load a field of each step
    assert entry["time"] == "point"
    assert [t for t, _ in fields["u"]] == list(range(len(rows)))
    loads = [float(v[0]) for _, v in fields["load"]]
    assert loads == pytest.approx([float(r["P"]) for r in rows], abs=1e-12)
    assert [float(r["P"]) for r in rows] == pytest.approx(entry["loads"], abs=1e-12)
    # a DE monolayer: every cell is of layer 1
    ((_, layer),) = fields["layer"]
    assert np.all(layer == 1.0)
    # the product of the principal stretches is J, near 1 for K/mu = 1e3, at every cell and step
    for (_, s1), (_, s2), (_, s3) in zip(fields["stretch_1"], fields["stretch_2"], fields["stretch_hoop"]):
        assert np.max(np.abs(s1 * s2 * s3 - 1.0)) < 2e-2
    # the critical mode at each flagged point of the branch (its limit point)
    flagged = [i for i, r in enumerate(rows) if r.get("event") in ("fold", "bifurcation")]
    assert flagged and [t for t, _ in fields["mode"]] == flagged
    assert all(np.linalg.norm(m) > 0 for _, m in fields["mode"])


def test_the_revolved_balloon_is_the_meridian_of_the_series_swept_around_the_axis(run):
    out = run
    (entry,) = json.loads((out / "fields" / "fields.json").read_text())["files"]["postbuckling"]["compression"]
    revolved = series(out / "fields" / entry["revolved"])
    section = series(out / "fields" / entry["series"])
    assert len(revolved["geometry"]) == entry["points"]
    assert [float(v[0]) for _, v in revolved["load"]] == pytest.approx(entry["loads"], abs=1e-6)
    with h5py.File(out / "fields" / entry["series"].replace(".xdmf", ".h5"), "r") as f:
        X = np.array(f["Mesh/mesh/geometry"])[:, :2]
    outer = np.isclose(np.hypot(X[:, 0], X[:, 1]), 1.0, atol=1e-9)
    for (_, x3), (_, u) in zip(revolved["geometry"], section["u"]):
        # the half plane y = 0, x >= 0 of the revolved points holds the deformed meridian
        cut = x3[(np.abs(x3[:, 1]) < 1e-12) & (x3[:, 0] >= 0)][:, [0, 2]]
        x = X[outer] + u[outer, :2]
        nearest = np.min(np.linalg.norm(cut[None, :, :] - x[:, None, :], axis=2), axis=1)
        assert np.max(nearest) < 1e-5  # single precision
        # a surface of revolution: every point's distance from the axis is that of a meridian point
        radius, height = np.hypot(x3[:, 0], x3[:, 1]), x3[:, 2]
        gap = np.min(np.abs(radius[:, None] - cut[None, :, 0]) + np.abs(height[:, None] - cut[None, :, 1]), axis=1)
        assert np.max(gap) < 1e-5
    with h5py.File(out / "fields" / entry["revolved"].replace(".xdmf", ".h5"), "r") as f:
        topology, surface = np.array(f["topology"]), np.array(f["surface"])
    assert topology.min() == 0 and topology.max() == len(surface) - 1
    assert set(np.unique(surface)) == {1, 3}


def test_a_rerun_from_the_store_writes_the_same_fields(run):
    out = run
    (entry,) = json.loads((out / "fields" / "fields.json").read_text())["files"]["postbuckling"]["compression"]
    first = series(out / "fields" / entry["series"])
    for f in (out / "fields").iterdir():
        f.unlink()
    assert main(["run", str(EXAMPLE), "--out", str(out), "--quiet"]) == 0
    again = series(out / "fields" / entry["series"])
    assert sorted(again) == sorted(first)
    for name in first:
        for (t1, a), (t2, b) in zip(first[name], again[name]):  # the modes: SLEPc's, to its tolerance
            assert t1 == t2 and np.allclose(a, b, rtol=0, atol=1e-6 if name == "mode" else 0), name


def test_fields_false_turns_them_off_and_other_values_are_refused(tmp_path):
    from reproduction.errors import InputError
    from reproduction.scene import Scene
    from reproduction.studies import fields

    scene = Scene.load(EXAMPLE)
    assert fields.wanted(scene, tmp_path) and not fields.wanted(scene, None)
    assert not fields.wanted(scene.replace(fem={"fields": False}), tmp_path)
    with pytest.raises(InputError, match="fem.fields"):
        scene.replace(fem={"fields": "no"})


def test_the_fem_ask_writes_its_fundamental_path_with_the_mode_at_its_bifurcation(tmp_path, capsys):
    """The example's balloon asked for `fem`: one step per point of the detection, at its load (monotone up to the
    bifurcation), and the critical mode at the located bifurcation's load; a rerun from the store writes them
    again.  A quiet run prints nothing, the finite elements' progress included."""
    from reproduction import pipeline
    from reproduction.scene import Scene
    from reproduction.store import Store

    scene = Scene.load(EXAMPLE).replace(asks=("fem",))
    store, folder = Store(tmp_path / "store"), tmp_path / "fields"
    (answer,) = pipeline.run(scene, store, quiet=True, fields=str(folder))["fem"].values()
    assert capsys.readouterr().err == ""
    (entry,) = answer["fields"]
    fields = series(folder / entry["series"])
    loads = [pt["P"] for pt in answer["points"]]
    assert entry["time"] == "load" and len(fields["u"]) == len(loads) == entry["points"]
    assert [t for t, _ in fields["u"]] == pytest.approx(loads, abs=1e-12)
    ((t_mode, mode),) = fields["mode"]
    assert t_mode == pytest.approx(answer["first"]["P"], abs=1e-12) and np.linalg.norm(mode) > 0
    assert len(series(folder / entry["revolved"])["geometry"]) == len(loads)
    first = {name: [a for _, a in steps] for name, steps in fields.items()}
    for f in folder.iterdir():
        f.unlink()
    pipeline.run(scene, store, quiet=True, fields=str(folder))
    again = series(folder / entry["series"])
    for name, arrays in first.items():
        assert all(np.array_equal(a, b) for a, (_, b) in zip(arrays, again[name])), name


@pytest.mark.slow
def test_the_3d_fem_ask_writes_the_shell_on_its_own_mesh(tmp_path):
    """`fem.model = "3d"`: the shell's fundamental path on its quadratic mesh (P2 displacement on the mesh's own
    nodes), one step per sample, and the first kernel vector of the crossing at its load; no revolved file."""
    from reproduction import pipeline
    from reproduction.scene import Scene
    from reproduction.store import Store

    scene = Scene.load(EXAMPLE).replace(asks=("fem",), fem={"model": "3d"})
    folder = tmp_path / "fields"
    (answer,) = pipeline.run(scene, Store(tmp_path / "store"), quiet=True, fields=str(folder))["fem"].values()
    (entry,) = answer["fields"]
    assert "revolved" not in entry and entry["series"].endswith("-fem3d.xdmf")
    fields = series(folder / entry["series"])
    loads = [pt["P"] for pt in answer["points"]]
    assert len(fields["u"]) == len(loads) and fields["u"][0][1].shape[1] == 3
    with h5py.File(folder / entry["series"].replace(".xdmf", ".h5"), "r") as f:
        assert np.array(f["Mesh/mesh/geometry"]).shape == (fields["u"][0][1].shape[0], 3)
    ((t_mode, _),) = fields["mode"]
    assert entry["time"] == "load" and t_mode == pytest.approx(answer["first"]["P"], abs=1e-12)


def test_a_detection_stored_without_its_states_says_so_and_writes_no_fields(tmp_path, capsys):
    from reproduction import pipeline
    from reproduction.scene import Scene
    from reproduction.store import Store

    scene = Scene.load(EXAMPLE).replace(asks=("fem",))
    store, folder = Store(tmp_path / "store"), tmp_path / "fields"
    pipeline.run(scene.replace(fem={"fields": False}), store, quiet=True, fields=str(folder))
    assert not folder.exists()
    capsys.readouterr()
    (answer,) = pipeline.run(scene, store, quiet=True, fields=str(folder))["fem"].values()
    assert answer["fields"] == [] and "fields of the fem ask are not written" in capsys.readouterr().err


# --- the commands: detect, which-branch (postbuckling: tests/cli/test_cli_postbuckling.py) -----------------------
DETECT = ["detect", "--td", "0.9", "--te", "1", "--mu-ratio", "10", "--V", "0.3", "--mesh", "coarse"]


def test_the_detect_command_writes_the_fields_of_its_path_into_out(tmp_path, capsys):
    """`detect --out DIR`: the detection kept in DIR (a rerun reads it) and its path in DIR/fields/, one step per
    point at its load, the mode at the bifurcation's load and the revolved balloon."""
    pytest.importorskip("dolfinx")
    out = tmp_path / "out"
    assert main([*DETECT, "--out", str(out), "--json", "--points"]) == 0
    answer = json.loads(capsys.readouterr().out)
    (entry,) = answer["fields"]
    fields = series(out / "fields" / entry["series"])
    loads = [pt["P"] for pt in answer["points"]]
    assert [t for t, _ in fields["u"]] == pytest.approx(loads, abs=1e-12) and entry["points"] == len(loads)
    ((t_mode, _),) = fields["mode"]
    assert t_mode == pytest.approx(answer["first"]["P"], abs=1e-12)
    assert len(series(out / "fields" / entry["revolved"])["geometry"]) == len(loads)
    index = json.loads((out / "fields" / "fields.json").read_text(encoding="utf-8"))
    assert [e["series"] for e in index["files"]["fem"]["compression"]] == [entry["series"]]
    (out / "fields" / entry["series"]).unlink()
    assert main([*DETECT, "--out", str(out), "--json", "--points"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["first"] == answer["first"] and (out / "fields" / entry["series"]).exists()


def test_detect_refuses_xdmf_with_out_in_one_line(tmp_path, capsys):
    code = main([*DETECT, "--out", str(tmp_path / "out"), "--xdmf", str(tmp_path / "c.xdmf")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: --xdmf and --out") and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


SHELL_SCENE = """asks = ["which_branch"]
[geometry]
td = 0.9
te = 1.0
[loading]
control = "P"
V = 0.3
side = "compression"
[fem]
model = "3d"
mesh = "coarse"
[which_branch]
types = ["O(2)^-"]
seeds = [1]
axisymmetric = false
imperfection = 1e-3
"""


def test_which_branch_writes_the_shell_moved_by_each_imperfection_with_the_end_of_its_path(tmp_path, monkeypatch):
    """The 3D paths (faked: the detection and the continuation are tests/fem/test_fem3d.py's) end in a state kept in
    the store beside the path; the fields are per path the coarse shell mesh moved radially by delta f (f of the
    path's type or seed) and the displacement of that state (u = s X, s = 0.01 for the type, 0.02 for the seed)
    at the path's last load.  A rerun reads paths and ends from the store and writes the same files."""
    pytest.importorskip("dolfinx")
    from types import SimpleNamespace

    from dolfinx import fem

    from reproduction import pipeline
    from reproduction.fem.shell import detect as detect3d
    from reproduction.fem.shell.problem import model_for
    from reproduction.physics import harmonics
    from reproduction.scene import Scene
    from reproduction.store import Store
    from reproduction.studies import which_branch as branches3d

    scene = Scene.from_toml(SHELL_SCENE)
    model = model_for(scene)
    w = fem.Function(model.W)
    w.sub(0).interpolate(lambda x: 0.01 * x)
    expansion, X = w.x.array[:model.n_owned].copy(), model.msh.geometry.x.copy()
    scale = {"O(2)^-": 1.0, "seed 1": 2.0}
    first = {"P": -0.05, "V": 0.3, "lambda_i": 0.97, "m": 5, "multiplicity": 11, "rank": 11, "purity": 0.99,
             "split": 0.004}
    computed = []

    def imperfect_path(problem, x_start, P_start, coefficients, side, amplitude, A_end, label="", quiet=True):
        computed.append(label)
        rows = [{"P": -0.045, "V": 0.3, "A": 0.01}, {"P": -0.03 * scale[label], "V": 0.3, "A": 0.06}]
        return {"limit": {"P": -0.045, "A": 0.01, "a": 0.01, "index": 0}, "A": 0.06, "a": 0.06, "type": "O(2)^-",
                "type_distance": 0.01, "rows": rows, "stability_end": {"n_unstable": 1},
                "end_state": scale[label] * expansion}

    monkeypatch.setattr(detect3d, "run_detection", lambda scene, side, log=None, comm=None, mesh=None: SimpleNamespace(
        out={"first": first, "mesh": "coarse", "dofs": model.n_dofs}, problem="problem", brackets=[("a", "b")]))
    monkeypatch.setattr(branches3d, "fundamental_at", lambda problem, a, P: "start")
    monkeypatch.setattr(branches3d, "imperfect_path", imperfect_path)
    store, folder = Store(tmp_path / "store"), tmp_path / "fields"
    (answer,) = pipeline.which_branch_answer(scene, store, log=lambda msg: None, fields=str(folder)).values()
    assert [e["branch"] for e in answer["fields"]] == ["O(2)^-", "seed 1"] and computed == ["O(2)^-", "seed 1"]
    coefficients = dict(branches3d.imperfections_of(5, ("O(2)^-",), (1,)))
    written = {}
    for entry in answer["fields"]:
        label = entry["branch"]
        ((t, u),) = series(folder / entry["series"])["u"]
        with h5py.File(folder / entry["series"].replace(".xdmf", ".h5"), "r") as f:
            geometry = np.array(f["Mesh/mesh/geometry"])
        direction = X / np.linalg.norm(X, axis=1)[:, None]
        moved = X + 1e-3 * harmonics.field(coefficients[label], direction)[:, None] * direction
        assert t == pytest.approx(-0.03 * scale[label], abs=1e-15)
        assert np.max(np.abs(geometry - moved)) < 1e-12  # the imperfect mesh, nodes in the model's order
        # u = s X less its mean over the imperfect wall (removed as the fields centre the balloon; 5e-9 and 1e-8 here)
        assert np.max(np.abs(u - 0.01 * scale[label] * X)) < 1e-6 * scale[label]
        written[label] = u
    assert len(list((tmp_path / "store").rglob("*.npy"))) == 2  # the two ends, beside the paths
    for f in folder.iterdir():
        f.unlink()
    (again,) = pipeline.which_branch_answer(scene, store, log=lambda msg: None, fields=str(folder)).values()
    assert computed == ["O(2)^-", "seed 1"] and [e["series"] for e in again["fields"]] == \
        [e["series"] for e in answer["fields"]]
    for entry in again["fields"]:
        ((_, u),) = series(folder / entry["series"])["u"]
        assert np.array_equal(u, written[entry["branch"]])
    # the command: `which-branch --out DIR` writes the same into DIR/fields/ (the store DIR)
    code = main(["which-branch", "--td", "0.9", "--te", "1", "--V", "0.3", "--mesh", "coarse", "--types", "O(2)^-",
                 "--seeds", "1", "--imperfection", "1e-3", "--no-axisymmetric", "--out", str(tmp_path / "cli"),
                 "--json"])
    assert code == 0
    files = sorted(f.name for f in (tmp_path / "cli" / "fields").glob("*.xdmf"))
    assert [name.rsplit("-", 1)[1] for name in files] == ["O2minus.xdmf", "seed1.xdmf"]
    for name in files:
        ((t, u),) = series(tmp_path / "cli" / "fields" / name)["u"]
        scale_of = 2.0 if "seed1" in name else 1.0
        assert t == pytest.approx(-0.03 * scale_of, abs=1e-15)
        assert np.max(np.abs(u - 0.01 * scale_of * X)) < 1e-6 * scale_of
