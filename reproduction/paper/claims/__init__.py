"""The paper's published numbers and statements, each a computation on the pipeline's results for the paper's scenes.

A claim names its figure or section, quotes the statement, gives the paper's value and a tolerance, and computes
the reproduced value from the answers of the scenes of `reproduction.paper` (the figures' scenes: what `make
figures` stored is read back, not computed again).  Its status is "reproduced" when the statement holds within
the tolerance, else "differs".  A claim expected to differ states what the project finds instead (`finding`, with
its own tolerance) and its computation checks that finding too, so that it fails when the documented value is lost
or moves; the numbers of its reason come from the computation.  A claim that needs a computation no figure makes
says why in `computes` and names those scenes (`scenes`): `make figures` computes them with the figures
(`compute`, the module figures/claims.py), so that the archive only reads (it reports any claim that still
computed something).  One way to register a claim: the `claim` decorator.  The same registry feeds
tests/paper/test_claims.py, the archive's REPRODUCTION.md and, at the authors' mesh, make bench.

The claims live by the paper's sections, registered in the paper's order:

* `elastic_monolayers`: Sec. 4.2.1, Figs. 3-4;
* `de_monolayers`: Sec. 4.2.2, Figs. 5-6;
* `bilayers`: Sec. 4.2.3, Figs. 7-8;
* `postbuckling`: Sec. 5.3, Figs. 9-13 (finite elements);
* `viscoelastic`: beyond the paper, the viscoelastic balloon's limit checks (docs/viscoelastic.md);

`common` holds the machinery (`Claim`, `Outcome`, `Context`, `claim`, `claims_table`) and the readers they share.
"""

from __future__ import annotations

import json

from reproduction import pipeline
from reproduction.paper.claims.common import CLAIMS, Claim, Context, Outcome, claim, claims_table, traced
from reproduction.scene import Scene
from reproduction.store import Store

# The sections register their claims when imported: this order (the paper's) is the claims' order, which the
# archive and the tests keep.
# isort: off
from reproduction.paper.claims import elastic_monolayers  # noqa: F401
from reproduction.paper.claims import de_monolayers  # noqa: F401
from reproduction.paper.claims import bilayers  # noqa: F401
from reproduction.paper.claims import postbuckling  # noqa: F401
from reproduction.paper.claims import viscoelastic  # noqa: F401
# isort: on

__all__ = ["CLAIMS", "Claim", "Context", "Outcome", "claim", "claims_table", "compute", "evaluate", "extra_scenes",
           "traced"]


def evaluate(include_slow: bool = True, context: Context | None = None, progress=None) -> list[dict]:
    """The rows of every claim of the registry (`CLAIMS` read here, so that a caller may narrow it), slow ones
    included unless `include_slow` is false; `progress(key)` after each."""
    context = context or Context()
    rows = []
    for c in CLAIMS:
        if include_slow or not c.slow:
            rows.append(c.evaluate(context))
            if progress is not None:
                progress(c.key)
    return rows


def extra_scenes(mesh: str = "coarse", include_slow: bool = True) -> list[Scene]:
    """The scenes the claims read that no figure lists (each claim's `scenes(mesh)`), once each (their names aside),
    in the claims' order; those of slow claims unless `include_slow` is false."""
    found = {}
    for c in CLAIMS:
        if c.scenes is not None and (include_slow or not c.slow):
            for scene in c.scenes(mesh):
                found.setdefault(json.dumps(scene.replace(name="").to_dict(), sort_keys=True), scene)
    return list(found.values())


def compute(store: Store, mesh: str = "coarse", workers: int | None = None, include_slow: bool = True,
            progress=None, quiet: bool = True) -> list[dict]:
    """Every claim's computation kept in `store`, for the archive to read: the claims' own scenes (`scenes`) first,
    their stability searches batched over `workers` processes (both cores by default), then each claim evaluated
    (what it computes beyond scenes, such as a grid of limit points, is kept by its `Context.memo`).  Returns the
    rows of `evaluate`; `quiet`: no progress line for the scenes."""
    pipeline.run_many(extra_scenes(mesh, include_slow), store, workers, label="claims", quiet=quiet)
    return evaluate(include_slow, Context(store, mesh), progress)
