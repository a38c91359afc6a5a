"""Electric breakdown along a loading path and the failure types of Fig. 1, on cases checked by hand."""

import dataclasses
import math

import numpy as np
import pytest

from reproduction import pipeline
from reproduction.errors import InputError
from reproduction.physics import breakdown, controls
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

GENT = Material()
DE = Geometry(0.9, 1.0)
COATED = (Geometry(0.9, 0.95), Material(mu_ratio=10.0))
VOLTAGE = Loading(control="V", P=0.0)


def thresholds_of(loading, g=DE, mat=GENT, bifurcation=None):
    path = controls.path_under(loading, g, mat, "extension")
    return path, breakdown.breakdown_limits(path, loading, g, mat, bifurcation)


@pytest.mark.parametrize("k", [0.0, 1.0])
def test_the_types_of_fig1_by_hand(k):
    """DE monolayer, voltage control at P̄ = 0: the field at the inner electrode Ē = Q̄/r_i^2 grows along the stable
    branch (so I/II is at the snap's field), a tiny Ē_B gives type I, a huge one type III, and II/III is where the
    field at the snap target equals Ē_B (the field of the jump at fixed V̄ grows up to the target)."""
    g, mat = DE, GENT
    ld = dataclasses.replace(VOLTAGE, breakdown_exponent=k)
    path, found = thresholds_of(ld, g, mat)
    snap, target = found.snap, found.target
    lam = np.linspace(path.start, snap["lambda_i"], 300)
    assert np.all(np.diff(controls.states(lam, ld, g, mat)["E"] / lam**k) > 0)
    assert found.before_snap == pytest.approx(snap["E"] / snap["lambda_i"] ** k, rel=1e-12)
    at_target = controls.state_at(target, ld, g, mat)
    assert at_target["V"] == pytest.approx(snap["V"], rel=1e-10)     # the target holds the snap's loads
    assert found.over_jump == pytest.approx(at_target["E"] / target**k, rel=1e-9)
    assert breakdown.failure_type(found, 1e-3) == "I" and breakdown.failure_type(found, 1e6) == "III"
    for level, below, above in ((found.before_snap, "I", "II"), (found.over_jump, "II", "III")):
        assert breakdown.failure_type(found, level * (1 - 1e-9)) == below
        assert breakdown.failure_type(found, level * (1 + 1e-9)) == above


def test_without_a_stiffened_branch_the_snap_ends_at_locking():
    """Coated balloon B of Fig. 7 (t^e = 0.95, μ^e/μ^d = 10) at P̄ = 0: past its minimum V̄(λ_i) rises again only
    to about 1.18 at the Gent locking of the DE, below the snap voltage 1.640: no target, and above the largest
    field of the jump the balloon is carried to locking instead of surviving."""
    g, mat = COATED
    path, found = thresholds_of(VOLTAGE, g, mat)
    assert found.snap["V"] == pytest.approx(1.640446, abs=1e-6) and found.target is None
    assert breakdown.failure_type(found, found.before_snap * (1 + 1e-9)) == "II"
    assert breakdown.failure_type(found, found.over_jump * (1 + 1e-9)) == "locking"


def test_the_breakdown_state_and_where_the_path_ends():
    """Type I at Ē_B0 = 0.8 (k = 1): the reported state has Ē = Ē_B0 λ_i^k, lies before the snap-through, and the
    path ended at breakdown stops there."""
    ld = dataclasses.replace(VOLTAGE, breakdown=0.8, breakdown_exponent=1.0)
    path = controls.path_under(ld, DE, GENT, "extension")
    fail = breakdown.failure(path, ld, DE, GENT)
    assert fail["type"] == "I"
    assert fail["E"] == pytest.approx(0.8 * fail["lambda_i"], rel=1e-12)
    assert fail["E_B"] == pytest.approx(fail["E"], rel=1e-12)
    assert path.start < fail["lambda_i"] < fail["snap"]["lambda_i"]
    assert fail["V"] == pytest.approx(controls.state_at(fail["lambda_i"], ld, DE, GENT)["V"], rel=1e-14)
    assert breakdown.ended(path, ld).end == pytest.approx(fail["lambda_i"], abs=1e-13)
    assert breakdown.ended(path, dataclasses.replace(ld, breakdown=None)) is path


def test_type_II_fails_at_the_snap_and_type_III_later_or_never():
    ld = dataclasses.replace(VOLTAGE, breakdown=2.0)
    path, found = thresholds_of(ld)
    fail = breakdown.failure(path, ld, DE, GENT)
    assert fail["type"] == "II" and fail["lambda_i"] == pytest.approx(found.snap["lambda_i"], rel=1e-14)
    survives = breakdown.failure(path, dataclasses.replace(ld, breakdown=1e3), DE, GENT)
    assert survives["type"] == "III" and survives["lambda_i"] is None and "reason" in survives


def test_charge_control_never_snaps_into_breakdown():
    """At fixed charge the DE monolayer has no snap-through: only "I" (the field grows with Q̄) or "none"."""
    ld = Loading(control="Q", P=0.0)
    path, found = thresholds_of(ld)
    assert found.snap is None and math.isnan(found.over_jump)
    assert breakdown.failure_type(found, 0.9 * found.before_snap) == "I"
    assert breakdown.failure_type(found, 1.1 * found.before_snap) == "none"


def test_a_bifurcation_before_the_snap_through():
    """A bifurcation before the snap ends the spherical path: "breakdown before bifurcation" up to the largest field
    before it, "bifurcation" above; one after the snap leaves the Fig. 1 types."""
    path, plain = thresholds_of(VOLTAGE)
    early = {"m": 1, "lambda_i": 1.2, "P": 0.0, "V": 0.68}
    _, found = thresholds_of(VOLTAGE, bifurcation=early)
    field = controls.state_at(1.2, VOLTAGE, DE, GENT)["E"]
    assert found.before_bifurcation == pytest.approx(field, rel=1e-12)
    assert breakdown.failure_type(found, field * (1 - 1e-9)) == "breakdown before bifurcation"
    assert breakdown.failure_type(found, field * (1 + 1e-9)) == "bifurcation"
    _, late = thresholds_of(VOLTAGE, bifurcation={**early, "lambda_i": 1.35})
    assert math.isnan(late.before_bifurcation)
    assert breakdown.failure_type(late, 2.0) == breakdown.failure_type(plain, 2.0)


def test_the_pipeline_ends_the_path_at_breakdown():
    """DE monolayer, voltage control at P̄ = 0, m = 1: necking at λ_i = 1.300512 (Ē = 1.1606), just before the
    snap-through.  Ē_B0 = 1: the path ends at breakdown first (necking no longer on it, kept in the failure);
    Ē_B0 = 1.5: the balloon necks first."""
    answers = {}
    for EB in (1.0, 1.5):
        scene = Scene(DE, GENT, dataclasses.replace(VOLTAGE, breakdown=EB), asks=("limit_points", "stability"),
                      stability=StabilitySettings(modes=(1,)))
        answers[EB] = pipeline.run(scene, quiet=True)
    first = answers[1.0]["stability"]["extension"]
    assert first["failure"]["type"] == "breakdown before bifurcation" and first["critical"] is None
    assert (first["end"] == pytest.approx(first["failure"]["lambda_i"], abs=1e-12)
            and first["failure"]["E"] == pytest.approx(1.0))
    assert first["failure"]["bifurcation"]["lambda_i"] == pytest.approx(1.300512, abs=1e-6)
    assert answers[1.0]["limit_points"]["failure"]["extension"]["type"] == "I"   # radial only: no bifurcation known
    necks = answers[1.5]["stability"]["extension"]
    assert necks["failure"]["type"] == "bifurcation" and necks["critical"]["m"] == 1
    assert necks["failure"]["lambda_i"] == pytest.approx(1.300512, abs=1e-6)
    assert necks["failure"]["E"] == pytest.approx(1.16031, abs=1e-5)


def test_bad_breakdown_settings_are_refused_and_a_broken_start_ends_at_once():
    with pytest.raises(InputError, match="needs a DE layer"):
        Scene(Geometry(1.0, 0.8), loading=Loading(breakdown=1.0))
    ld = Loading(control="P", V=0.3, breakdown=0.1)   # the pressure-free state at V̄ = 0.3 has Ē = 0.3427
    path = controls.path_under(ld, DE, GENT, "extension")
    assert breakdown.ended(path, ld).end == path.start
    assert breakdown.failure(path, ld, DE, GENT)["lambda_i"] == path.start
    with pytest.raises(InputError, match="needs a breakdown field"):
        breakdown.failure(controls.path_under(VOLTAGE, DE, GENT, "extension"), VOLTAGE, DE, GENT)
