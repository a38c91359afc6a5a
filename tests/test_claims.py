"""Every published number or statement in the registry: it holds, or differs exactly as documented."""

import pytest

from reproduction.claims import CLAIMS


@pytest.mark.parametrize("claim", [pytest.param(c, marks=pytest.mark.slow) if c.slow else c for c in CLAIMS],
                         ids=[c.key for c in CLAIMS])
def test_claim(claim):
    row = claim.evaluate()
    assert row["status"] == claim.expected, (
        f"{claim.figure}: paper says {claim.paper_value!r}; computed {row['reproduced_value']}")
    if claim.expected == "differs":
        assert claim.reason, "a documented difference needs its reason"
