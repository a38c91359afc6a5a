"""Every published number or statement in the registry: it holds, or differs exactly as documented (and then what
the project finds instead holds, within its own tolerance).  One store per session: the claims share the scenes
they read, as they share the figures' store in `make archive` (the session's `paper_store`, which the viscoelastic
figures' test fills too)."""

import pytest

from reproduction.paper.claims import CLAIMS, Context


@pytest.fixture(scope="session")
def context(paper_store):
    return Context(paper_store, mesh="coarse")


def test_the_registry_lists_the_sections_in_the_papers_order():
    """Keys unique (the archive's rows and the test ids), and the claims of each section together, the sections in
    the paper's order (4.2.1, 4.2.2, 4.2.3, 5.3), then beyond the paper (viscoelastic)."""
    keys = [c.key for c in CLAIMS]
    assert len(set(keys)) == len(keys)
    sections = [c.compute.__module__.rpartition(".")[2] for c in CLAIMS]
    order = list(dict.fromkeys(sections))
    assert order == ["elastic_monolayers", "de_monolayers", "bilayers", "postbuckling", "viscoelastic"]
    assert sections == sorted(sections, key=order.index)


@pytest.mark.parametrize("claim", [pytest.param(c, marks=pytest.mark.slow) if c.slow else c for c in CLAIMS],
                         ids=[c.key for c in CLAIMS])
def test_claim(claim, context):
    row = claim.evaluate(context)
    assert row["status"] == claim.expected, (
        f"{claim.figure}: paper says {claim.paper_value!r}; computed {row['reproduced_value']}")
    if claim.expected == "differs":
        assert row["reason"], "a documented difference needs its reason"
        assert row["finding_holds"] is True, (
            f"{claim.key}: the documented finding ({claim.finding}) no longer holds: {row['reproduced_value']}")


def test_fig6_traced_curves_agree_with_the_claims_fresh_searches(context):
    """Fig. 6 draws the traced curves; Sec. 4.2.2's claims read fresh searches at five walls (V̄ = 0.1 in
    compression, V̄ = 0.3 in extension, both in the claims' store once the claims ran).  There the traced first
    root is the fresh one, mode and stretch, to 1e-8 (each a root of the same function to 1e-10)."""
    from reproduction import paper
    from reproduction.paper.claims import traced

    for V, side, key in ((0.1, "compression", "critical_in_modes"), (0.3, "extension", "critical")):
        envelope = traced(context, "fig06", (V, side))["envelope"]
        for td in paper.FIG6_SAMPLES:
            scene = (paper.de_monolayer(td, V, side) if side == "compression" else paper.de_monolayer(td, V)
                     if td == paper.FIG5_TD else paper.de_monolayer(td, V, side, paper.PAPER_SEARCH))
            fresh = context.stability(scene, side)[key]
            found = [e for e in envelope if e["td"] == pytest.approx(td, abs=1e-12)]
            assert len(found) == 1, f"t^d = {td}: {len(found)} traced points"
            assert found[0]["m"] == fresh["m"]
            assert found[0]["lambda_i"] == pytest.approx(fresh["lambda_i"], abs=1e-8)
