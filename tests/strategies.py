"""Hypothesis strategies shared by the property-based tests."""

import math

from hypothesis import strategies as st

from reproduction.scene import Geometry, Material


def walls(min_ratio: float = 0.2, max_ratio: float = 0.995):
    """Random valid (Geometry, Material): bilayer, DE or elastic monolayer, mu^e/mu^d in [1e-2, 1e3], Gent
    parameter in [5, 500] or neo-Hookean."""
    ratios = st.floats(min_ratio, max_ratio)
    return st.builds(
        lambda td, te, log_mu, G, which: (Geometry(td if which != "elastic" else 1.0, te if which != "de" else 1.0),
                                          Material(mu_ratio=10.0**log_mu, Gd=G, Ge=G)),
        ratios, ratios, st.floats(-2, 3), st.one_of(st.just(math.inf), st.floats(5.0, 500.0)),
        st.sampled_from(["bilayer", "de", "elastic"]))
