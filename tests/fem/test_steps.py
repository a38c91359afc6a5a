"""The finite-element steps of a scene (`scene.settings.Stepping`) and their continuation settings (`fem.steps`)."""

import dataclasses

import pytest

from reproduction import continuation
from reproduction.errors import InputError
from reproduction.fem.steps import arclength_settings, direction_of
from reproduction.scene import FemSettings, PostbucklingSettings, Scene
from reproduction.scene.settings import Stepping

STEP_FIELDS = ("ds", "ds_min", "ds_max", "max_steps")


def test_both_settings_take_their_steps_from_stepping():
    fem, pb, steps = FemSettings(), PostbucklingSettings(), Stepping()
    assert isinstance(fem, Stepping) and isinstance(pb, Stepping)
    for name in STEP_FIELDS:
        assert getattr(fem, name) == getattr(steps, name)
        if name != "ds_max":
            assert getattr(pb, name) == getattr(steps, name)
    assert pb.ds_max == 0.04 and steps.ds_max == 0.1


def test_flat_scene_keys_still_set_the_steps():
    text = ("[geometry]\ntd = 0.9\nte = 0.9\n\n[fem]\nds = 0.02\nmax_steps = 7\n\n"
            "[postbuckling]\nds_min = 1e-05\n")
    scene = Scene.from_toml(text)
    assert (scene.fem.ds, scene.fem.ds_min, scene.fem.ds_max, scene.fem.max_steps) == (0.02, 1e-6, 0.1, 7)
    pb = scene.postbuckling
    assert (pb.ds, pb.ds_min, pb.ds_max, pb.max_steps) == (0.01, 1e-5, 0.04, 400)
    assert Scene.from_toml(scene.to_toml()) == scene
    assert {name: scene.to_dict()["fem"][name] for name in STEP_FIELDS} == {"ds": 0.02, "ds_min": 1e-6,
                                                                           "ds_max": 0.1, "max_steps": 7}


@pytest.mark.parametrize("kind, section", [(FemSettings, "fem"), (PostbucklingSettings, "postbuckling")])
def test_bad_steps_are_refused_naming_the_table(kind, section):
    with pytest.raises(InputError, match=rf"\[{section}\] steps must satisfy ds_min <= ds <= ds_max"):
        kind(ds=0.05, ds_max=0.02)
    with pytest.raises(InputError, match="max_steps = 0 must be >= 1"):
        kind(max_steps=0)


def test_arclength_settings_carry_the_steps_and_the_changes():
    steps = FemSettings(ds=0.02, ds_min=1e-5, ds_max=0.05, max_steps=9)
    s = arclength_settings(steps, -1)
    assert (s.ds, s.ds_min, s.ds_max, s.max_steps, s.direction) == (0.02, 1e-5, 0.05, 9, -1)
    assert dataclasses.replace(s, ds=0.01, ds_min=1e-6, ds_max=0.1, max_steps=200, direction=-1) \
        == continuation.Settings()  # everything else is the engine's default
    base = continuation.Settings(predictor="quadratic", reuse_factorisation=True)
    t = arclength_settings(steps, 1, base, ds_max=0.03, p_min=-1.0)
    assert (t.predictor, t.reuse_factorisation, t.ds_max, t.p_min, t.direction) == ("quadratic", True, 0.03, -1.0, 1)
    with pytest.raises(InputError, match="step sizes must satisfy"):
        arclength_settings(steps, 1, ds_max=0.01)  # below ds: the engine refuses it


def test_direction_of_a_side():
    assert (direction_of("compression"), direction_of("extension")) == (-1, 1)
    with pytest.raises(InputError, match="side 'sideways': expected compression or extension"):
        direction_of("sideways")
