"""Scenes validate themselves, are immutable, serialise, and decide which physics is present."""

import dataclasses
import re
import math

import pytest

from reproduction.errors import InputError
from reproduction.scene import FemSettings, Geometry, Loading, Material, Scene, StabilitySettings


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
    (lambda: Loading(control="Q"), "unknown control"),
    (lambda: Loading(V=-0.1), ">= 0"),
    (lambda: StabilitySettings(modes=(0, 1)), "m = 0"),
    (lambda: StabilitySettings(electrical="floating"), "unknown electrical"),
    (lambda: FemSettings(mesh="fine"), "unknown mesh"),
    (lambda: FemSettings(K=0), "positive"),
    (lambda: Scene(Geometry(1.0, 0.8), loading=Loading(V=0.1)), "needs a DE layer"),
    (lambda: Scene(Geometry(0.9, 0.8), asks=("everything",)), "unknown request"),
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
                  asks=("fundamental", "limit_points"), stability=StabilitySettings(modes=(2, 5)), name="B")
    assert Scene.from_json(scene.to_json()) == scene
    assert Scene.from_toml(scene.to_toml()) == scene
    assert math.isinf(Scene.from_toml(scene.to_toml()).material.Gd)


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
