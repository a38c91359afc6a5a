"""Scenes validate themselves, are immutable, serialise, and decide which physics is present."""

import dataclasses
import math
import re

import pytest

from reproduction.errors import InputError
from reproduction.scene import (
    FemSettings,
    Geometry,
    Loading,
    Material,
    PostbucklingSettings,
    Scene,
    StabilitySettings,
    WhichBranchSettings,
    default,
)


def bilayer(**loading):
    return Scene(Geometry(0.9, 0.95), Material(mu_ratio=10.0), Loading(**loading), asks=("fundamental", "stability"))


@pytest.mark.parametrize("make, words", [
    (lambda: Geometry(0.0, 0.9), "outside (0, 1]"),
    (lambda: Geometry(0.9, 1.2), "outside (0, 1]"),
    (lambda: Geometry(-0.1, 0.9), "outside (0, 1]"),
    (lambda: Geometry(1.0, 1.0), "no wall"),
    (lambda: Geometry("thick", 0.9), "must be a number"),
    (lambda: Material(mu_ratio=0.0), "positive"),
    (lambda: Material(mu_ratio=-2.0), "positive"),
    (lambda: Material(Gd=0.0), "positive"),
    (lambda: Material(Ge=-5.0), "positive"),
    (lambda: Material(model="mooney"), "unknown material model"),
    (lambda: Loading(control="T"), "unknown control"),
    (lambda: Loading(V=float("nan")), "NaN"),
    (lambda: Loading(P=float("inf")), "finite"),
    (lambda: Loading(side="up"), "unknown side"),
    (lambda: Material(mu_ratio=1e308), "outside"),
    (lambda: Material(Gd=-math.inf), "positive"),
    (lambda: StabilitySettings(modes="1-100000000"), "above"),
    (lambda: StabilitySettings(modes=(2,), beyond=(2, 3)), "both in modes and beyond"),
    (lambda: StabilitySettings(xtol=0.5), "tolerance"),
    (lambda: PostbucklingSettings(delta_A=0.0), "imperfection"),
    (lambda: PostbucklingSettings(P_min=0.1), "contain"),
    (lambda: PostbucklingSettings(signs="++"), "unknown imperfection signs"),
    (lambda: FemSettings(ds=1.0, ds_max=0.1), "ds_min <= ds <= ds_max"),
    (lambda: FemSettings(max_steps=2.5), "integer"),
    (lambda: Scene(Geometry(0.9, 0.8), loading=Loading(control="V"), asks=("postbuckling",)), "must be P"),
    (lambda: Loading(V=-0.1), ">= 0"),
    (lambda: StabilitySettings(modes=(0, 1)), "m = 0"),
    (lambda: StabilitySettings(electrical="floating"), "unknown electrical"),
    (lambda: FemSettings(mesh="fine"), "unknown mesh"),
    (lambda: FemSettings(K=0), "positive"),
    (lambda: Scene(Geometry(1.0, 0.8), loading=Loading(V=0.1)), "needs a DE layer"),
    (lambda: Scene(Geometry(0.9, 0.8), asks=("everything",)), "unknown request"),
    (lambda: WhichBranchSettings(imperfection=0.5), "0 < delta < 0.01"),
    (lambda: WhichBranchSettings(A_end=-1.0), "must lie in (0, 1)"),
    (lambda: WhichBranchSettings(seeds=(1, 2.5)), "integer"),
    (lambda: WhichBranchSettings(axisymmetric="yes"), "true or false"),
    (lambda: Scene(Geometry(0.9, 1.0), asks=("which_branch",)), "fem.model = '3d'"),
    (lambda: Scene(Geometry(0.9, 1.0), loading=Loading(control="V"), asks=("which_branch",),
                   fem=FemSettings(model="3d")), "pressure-controlled"),
])
def test_invalid_scenes_are_rejected_with_a_reason(make, words):
    with pytest.raises(InputError, match=re.escape(words)):
        make()


def test_scene_is_immutable():
    scene = bilayer(V=0.3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.geometry.td = 0.5
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.asks = ()


def test_round_trip_json_and_toml():
    scene = Scene(Geometry(0.9, 0.95), Material.neo_hookean(3.0), Loading(control="V", P=0.06, lambda_range=(1.0, 4.0)),
                  asks=("fundamental", "limit_points"), stability=StabilitySettings(modes=(2, 5), beyond="6-9"),
                  postbuckling=PostbucklingSettings(signs="-", A_max=0.5), name="B")
    assert Scene.from_json(scene.to_json()) == scene
    assert Scene.from_toml(scene.to_toml()) == scene
    assert math.isinf(Scene.from_toml(scene.to_toml()).material.Gd)
    assert scene.to_dict()["stability"]["beyond"] == "6-9"        # ranges stay compact in files
    asked = Scene(Geometry(0.9, 0.9), loading=Loading(V=0.3), asks=("which_branch",), fem=FemSettings(model="3d"),
                  which_branch=WhichBranchSettings(seeds=(), types=("O(2)+", "O-"), axisymmetric=False))
    assert Scene.from_toml(asked.to_toml()) == asked and Scene.from_json(asked.to_json()) == asked
    assert asked.needs_finite_elements and asked.which_branch.types == ("O(2)+", "O-")
    assert scene.stability.beyond == (6, 7, 8, 9)


def test_each_default_is_defined_once():
    """Front-ends read the defaults from the scene's parts (the command line shows them)."""
    from reproduction import cli

    assert default(Material, "Gd") == 97.2 and default(FemSettings, "mesh") == "coarse"
    assert cli.build_parser().parse_args(["detect", "--td", "0.9", "--te", "1", "--V", "0.3"]).mesh == "coarse"
    assert cli.build_parser().parse_args(["critical", "--td", "0.9", "--te", "1", "--V", "0"]).gent == 97.2
    assert PostbucklingSettings().deltas == (1e-5, -1e-5)


def test_unknown_options_in_files_are_rejected():
    with pytest.raises(InputError, match="unknown option"):
        Scene.from_dict({"geometry": {"td": 0.9, "te": 1.0, "tf": 0.3}})
    with pytest.raises(InputError, match="unknown scene section"):
        Scene.from_dict({"geometry": {"td": 0.9, "te": 1.0}, "solver": {}})
    with pytest.raises(InputError, match="not valid TOML"):
        Scene.from_toml("[geometry\ntd = 1")


def test_physics_present():
    assert bilayer(V=0.3).has_electric_field
    assert not bilayer(V=0.0).has_electric_field            # no voltage: no electric problem
    assert bilayer(control="V", P=0.0).has_electric_field   # a voltage-controlled path has one
    elastic = Scene(Geometry(1.0, 0.7))
    assert not elastic.has_electric_field and not elastic.has_de_layer and elastic.has_elastic_layer
    de = Scene(Geometry(0.9, 1.0), loading=Loading(V=0.3))
    assert de.has_electric_field and not de.has_elastic_layer
    assert not bilayer(V=0.3).needs_finite_elements
    assert Scene(Geometry(0.9, 0.8), asks=("postbuckling",)).needs_finite_elements
    assert Loading(control="V").sides == ("extension",) and Loading(side="both").sides == ("compression", "extension")


def test_every_scene_field_is_documented():
    """docs/scenes.md has a row for every field of every section (and no row for a field that is gone)."""
    import dataclasses
    from pathlib import Path

    from reproduction.scene import PARTS

    text = (Path(__file__).resolve().parents[2] / "docs" / "scenes.md").read_text(encoding="utf-8")
    sections = {s.split("]`", 1)[0]: s for s in text.split("## `[")[1:]}
    for name, kind in PARTS.items():
        rows = {line.split("`")[1] for line in sections[name].splitlines() if line.startswith("| `")}
        assert rows == {f.name for f in dataclasses.fields(kind)}, name
