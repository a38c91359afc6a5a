"""The claims' machinery: a claim and its outcome, the context it computes with, the registry's decorator, the
table of the archive, and the small readers of the pipeline's answers that the sections share.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from reproduction import paper, pipeline
from reproduction.pipeline.report import markdown_table
from reproduction.scene import Scene
from reproduction.store import Store


@dataclass(frozen=True)
class Outcome:
    reproduced: str            # the computed value(s), as printed in the table
    holds: bool                # does the paper's statement hold within the tolerance?
    detail: str = ""           # what was computed; for a difference, why (numbers from the computation)
    finding: bool | None = None  # for a claim expected to differ: does the documented finding hold?


class Context:
    """What a claim computes with: the results store the figures filled, and the finite-element mesh density."""

    def __init__(self, store: Store | None = None, mesh: str = "coarse"):
        self.store = store or Store(None)
        self.mesh = mesh

    def answers(self, scene: Scene) -> dict:
        return pipeline.run(scene, self.store, quiet=True)

    def stability(self, scene: Scene, side: str) -> dict:
        return pipeline.stability_answers([(scene, side)], self.store)[0]

    def memo(self, kind: str, parts: dict, compute: Callable):
        return self.store.memo(kind, parts, compute)

    def branches(self, scene: Scene, side: str) -> dict:
        """{signed delta A: BranchRun} of a post-buckling scene."""
        return {run.delta_A: run for run in pipeline.branches(scene, side, self.store)}


@dataclass(frozen=True)
class Claim:
    key: str
    figure: str
    statement: str
    paper_value: str
    tolerance: str
    compute: Callable[[Context], Outcome]
    expected: str = "reproduced"  # or "differs": then `finding` says what is found instead
    finding: str = ""
    slow: bool = False
    computes: str = ""            # why the claim computes what no figure stores ("" : it reads the figures' results)
    finite_elements: bool = False  # computed on the context's mesh (coarse in tests, the paper's in make bench)
    scenes: Callable[[str], list[Scene]] | None = None  # mesh -> the scenes it reads that no figure lists

    def evaluate(self, context: Context | None = None) -> dict:
        context = context or Context()
        misses, written = context.store.misses, context.store.written()
        outcome = self.compute(context)
        # results computed here, by this process or by its workers (who write into the same store)
        computed = max(context.store.misses - misses, context.store.written() - written)
        status = "reproduced" if outcome.holds else "differs"
        return {"key": self.key, "figure": self.figure, "statement": self.statement,
                "paper_value": self.paper_value, "reproduced_value": outcome.reproduced,
                "tolerance": self.tolerance, "status": status, "expected": self.expected,
                "finding": self.finding, "finding_holds": outcome.finding, "reason": outcome.detail,
                "computed": computed, "computes": self.computes}


CLAIMS: list[Claim] = []


def claim(key, figure, statement, paper_value, tolerance, expected="reproduced", finding="", slow=False, computes="",
          finite_elements=False, scenes=None):
    """Register `compute(context) -> Outcome` as a claim (the one way to add one).  A claim that `computes` what no
    figure stores names the scenes it reads (`scenes(mesh) -> [Scene]`), so that `make figures` computes them with
    the figures, their stability searches batched over both cores, and the archive reads them back."""
    if expected not in ("reproduced", "differs"):
        raise ValueError(f"claim {key}: expected must be 'reproduced' or 'differs'")
    if (expected == "differs") != bool(finding):
        raise ValueError(f"claim {key}: a claim expected to differ states its finding, and only such a claim")
    if scenes is not None and not computes:
        raise ValueError(f"claim {key}: a claim that names its own scenes says why no figure computes them")

    def register(compute):
        CLAIMS.append(Claim(key, figure, statement, paper_value, tolerance, compute, expected, finding, slow, computes,
                            finite_elements, scenes))
        return compute
    return register


def claims_table(rows: list[dict]) -> str:
    """The markdown table of evaluated claims (the archive's REPRODUCTION.md): one row per claim, the finding of a
    claim expected to differ before its detail, cells escaped so that a "|" or a line break keeps the table."""
    cell = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    return markdown_table(
        [{"figure": cell(r["figure"]), "statement": cell(r["statement"]), "paper": cell(r["paper_value"]),
          "reproduced": cell(r["reproduced_value"]), "tolerance": cell(r["tolerance"]), "status": cell(r["status"]),
          "finding / detail": cell((f"{r['finding']} — " if r["finding"] else "") + r["reason"])} for r in rows],
        ["figure", "statement", "paper", "reproduced", "tolerance", "status", "finding / detail"])


# --- small readers of the answers -------------------------------------------------------------------------------
def traced(ctx, figure: str, key):
    """The answer of a figure's traced scene (`paper.traces`: it asks "trace"), read from the store."""
    return pipeline.run(paper.traces(figure)[key], ctx.store, quiet=True)["trace"]


def first_bifurcation(context: Context, scene: Scene, side: str, key: str = "critical"):
    """The first bifurcation on a side of the scene's path (`key`: over every mode searched, or "critical_in_modes":
    over the paper's modes), None if none."""
    return context.stability(scene, side)[key]


def mode_root(context: Context, scene: Scene, side: str, m: int):
    """The first root of mode m on a side of the scene's path ({m, lambda_i, P, V}, lambda_i None if none)."""
    return next(p for p in context.stability(scene, side)["modes"] if p["m"] == m)
