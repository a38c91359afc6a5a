"""`reproduction.paper.claims.compute`, what `make figures` runs last (figures/claims.py): the scenes the claims read
beyond the figures, computed once, so that the archive only reads."""

import json

from reproduction.paper.claims import CLAIMS, Context
from reproduction.store import Store


def test_the_claims_own_scenes_are_listed_once_with_their_reason():
    """Every claim that names its own scenes says why no figure computes them; the list holds each scene once (a
    scene two claims read, such as a snap window of both Fig. 5 and Fig. 6, is computed once)."""
    from reproduction.paper import claims

    named = [c for c in CLAIMS if c.scenes is not None]
    assert named and all(c.computes for c in named)
    listed = claims.extra_scenes()
    keys = [json.dumps(s.replace(name="").to_dict(), sort_keys=True) for s in listed]
    assert len(set(keys)) == len(keys) < sum(len(c.scenes("coarse")) for c in named)
    # the thick walls' modes 12..60 are a slow claim's
    assert len(claims.extra_scenes(include_slow=False)) < len(listed)


def test_after_compute_a_claim_reads_everything_from_the_store(tmp_path, monkeypatch):
    """`claims.compute` (what `make figures` runs last) keeps in the store what a claim reads: its own scene (here the
    ramp of a material without branch moduli) is computed before the claim is evaluated, so that the evaluation,
    then and again, computes nothing."""
    from reproduction.paper import claims

    monkeypatch.setattr(claims, "CLAIMS", [c for c in CLAIMS if c.key == "viscous-zero-branches"])
    store = Store(tmp_path)
    (row,) = claims.compute(store, workers=1)
    assert row["status"] == "reproduced" and row["computed"] == 0 and store.misses >= 1
    (again,) = claims.evaluate(context=Context(Store(tmp_path)))
    assert again["computed"] == 0 and again["reproduced_value"] == row["reproduced_value"]
