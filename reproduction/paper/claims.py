"""The paper's published numbers and statements, each a computation on the pipeline's results for the paper's scenes.

A claim names its figure or section, quotes the statement, gives the paper's value and a tolerance, and computes
the reproduced value from the answers of the scenes of `reproduction.paper` (the figures' scenes: what `make
figures` stored is read back, not computed again).  Its status is "reproduced" when the statement holds within
the tolerance, else "differs".  A claim expected to differ states what the project finds instead (`finding`, with
its own tolerance) and its computation checks that finding too, so that it fails when the documented value is lost
or moves; the numbers of its reason come from the computation.  A claim that needs a computation no figure makes
says why in `computes` (the archive reports it).  One way to register a claim: the `claim` decorator.  The same
registry feeds tests/test_claims.py, the archive's REPRODUCTION.md and, at the authors' mesh, make bench.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from reproduction import paper, pipeline
from reproduction.physics import radial
from reproduction.scene import Geometry, Material, Scene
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
          finite_elements=False):
    """Register `compute(context) -> Outcome` as a claim (the one way to add one)."""
    if expected not in ("reproduced", "differs"):
        raise ValueError(f"claim {key}: expected must be 'reproduced' or 'differs'")
    if (expected == "differs") != bool(finding):
        raise ValueError(f"claim {key}: a claim expected to differ states its finding, and only such a claim")

    def register(compute):
        CLAIMS.append(Claim(key, figure, statement, paper_value, tolerance, compute, expected, finding, slow, computes,
                            finite_elements))
        return compute
    return register


def evaluate(include_slow: bool = True, context: Context | None = None, progress=None) -> list[dict]:
    context = context or Context()
    rows = []
    for c in CLAIMS:
        if include_slow or not c.slow:
            rows.append(c.evaluate(context))
            if progress is not None:
                progress(c.key)
    return rows


def markdown_table(rows: list[dict]) -> str:
    head = ("| figure | statement | paper | reproduced | tolerance | status | finding / detail |\n"
            "|---|---|---|---|---|---|---|\n")
    cell = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    return head + "".join(
        "| " + " | ".join(cell(r[k]) for k in ("figure", "statement", "paper_value", "reproduced_value", "tolerance",
                                                "status")) + " | " + cell(
            (f"{r['finding']} — " if r["finding"] else "") + r["reason"]) + " |\n" for r in rows)


# --- small readers of the answers -------------------------------------------------------------------------------
def _traced(ctx, figure: str, key):
    """A traced computation of a figure (`paper.traces`), read from the store."""
    from reproduction.boundaries import trace

    what, scene, arguments = paper.traces(figure)[key]
    return trace.stored(ctx.store, what, scene, **arguments)


def _switch(traced: dict, from_m: int, to_m: int) -> dict:
    return next(s for s in traced["switches"] if (s["from"], s["to"]) == (from_m, to_m))


def _critical(context: Context, scene: Scene, side: str, key: str = "critical"):
    return context.stability(scene, side)[key]


def _limit_points(context: Context, scene: Scene) -> dict:
    return pipeline.limit_points(scene)


def _mode_root(context: Context, scene: Scene, side: str, m: int):
    """The first root of mode m on a side of the scene's path ({m, lambda_i, P, V}, lambda_i None if none)."""
    return next(p for p in context.stability(scene, side)["modes"] if p["m"] == m)


# --- Section 4.2.1, Figs. 3-4: elastic monolayers ----------------------------------------------------------------
@claim("fig3-snap-order", "Fig. 3",
       "the critical internal pressure for triggering the snap-through of a thin balloon is smaller than "
       "that of a thick balloon", "P_snap(0.9) < P_snap(0.6) < P_snap(0.4)", "ordering")
def _snap_order(ctx):
    peaks = {te: _limit_points(ctx, paper.elastic_monolayer(te))["limit_points"][0] for te in paper.FIG3_WALLS}
    text = ", ".join(f"t^e={te}: P̄={p['P']:.4f} at λ_i={p['lambda_i']:.4f}" for te, p in peaks.items())
    return Outcome(text, peaks[0.9]["P"] < peaks[0.6]["P"] < peaks[0.4]["P"])


@claim("fig3-gent-lock", "Fig. 3 / Sec. 4.2.1", "due to the strain-stiffening effect of the material, the internal "
       "pressure increases again as the stretch approaches the extensible limit of the material",
       "P̄ rises after the snap-through minimum, up to the locking stretch", "dP̄/dλ_i > 0 from the minimum to 0.999 of "
       "the locking stretch, and P̄ there above the snap-through maximum")
def _gent_lock(ctx):
    rows, holds = [], True
    for te in paper.FIG3_WALLS:
        scene = paper.elastic_monolayer(te)
        points = _limit_points(ctx, scene)["limit_points"]
        peak, dip = points[0], points[1]
        _, lock = radial.stretch_range(scene.geometry, scene.material)
        lam = np.linspace(dip["lambda_i"], dip["lambda_i"] + 0.999 * (lock - dip["lambda_i"]), 400)[1:]
        P = radial.pressure(lam, 0.0, scene.geometry, scene.material)
        rising = bool(np.all(np.diff(P) > 0))
        rows.append(f"t^e={te}: P̄ {dip['P']:.4f} at λ_i={dip['lambda_i']:.3f} -> {P[-1]:.3f} at λ_i={lam[-1]:.3f} "
                    f"(lock {lock:.3f}; maximum {peak['P']:.4f})")
        holds &= rising and P[-1] > peak["P"]
    return Outcome("; ".join(rows), holds)


@claim("fig3-thin-buckles-first", "Fig. 3 / Sec. 4.2.1", "compared with a thick-walled balloon, a balloon with a "
       "smaller thickness is more susceptible to buckling; a critical compression (P̄ < 0) is required",
       "P_c(0.4) < P_c(0.6) < P_c(0.9) < 0", "ordering")
def _fig3_susceptible(ctx):
    c = {te: _critical(ctx, paper.elastic_monolayer(te), "compression") for te in paper.FIG3_WALLS}
    text = ", ".join(f"t^e={te}: P̄_c={o['P']:.4f} (m={o['m']})" for te, o in c.items())
    return Outcome(text, c[0.4]["P"] < c[0.6]["P"] < c[0.9]["P"] < 0.0)


@claim("fig3-inner-wrinkles", "Fig. 3 / Sec. 4.2.1", "the outer contour of a buckled thick-walled balloon maintains "
       "the spherical configuration and wrinkles appear on the inner face, while for a thin-walled balloon buckling "
       "affects the whole body", "|U_r(r_o)|/|U_r(r_i)| ≪ 1 (t^e = 0.4), ~1 (t^e = 0.6, 0.9)", "< 0.01 and > 0.5")
def _fig3_shapes(ctx):
    ratios = {}
    for te in paper.FIG3_WALLS:
        scene = paper.elastic_monolayer(te)
        c = _critical(ctx, scene, "compression")
        ratios[te] = (c["m"], pipeline.mode_shape(scene, "compression", c).surface_ratio())
    text = ", ".join(f"t^e={te}: m={m}, ratio {r:.4f}" for te, (m, r) in ratios.items())
    return Outcome(text, ratios[0.4][1] < 0.01 and ratios[0.6][1] > 0.5 and ratios[0.9][1] > 0.5)


@claim("fig4-plateau", "Fig. 4 / Sec. 4.2.1",
       "for thick balloons with t^e <= 0.45 buckling occurs once λ_i reaches λ_i^c = 0.684, independently of the "
       "thickness (modes 1..11 as the paper; no mode up to 60 comes first)", "0.684 for t^e <= 0.45",
       "±0.001 (three digits); spread over t^e < 1e-4; edge of the plateau 0.45 ± 0.01")
def _fig4_plateau(ctx):
    tes = (0.3, 0.36, 0.4, 0.44)
    answers = [ctx.stability(paper.elastic_monolayer(te, asks=("stability",)), "compression") for te in tes]
    lam = [a["critical_in_modes"]["lambda_i"] for a in answers]
    same = all(a["critical"]["m"] == a["critical_in_modes"]["m"] for a in answers)
    traced = _traced(ctx, "fig04", "paper")
    first = traced["switches"][0]
    edge = first["te"]
    plateau = [e["lambda_i"] for e in traced["envelope"] if e["te"] <= edge]
    text = (", ".join(f"t^e={te}: {l:.5f} (m={a['critical_in_modes']['m']})" for te, l, a in zip(tes, lam, answers))
            + f"; same over m <= 60: {same}; traced: {len(plateau)} points within {max(plateau) - min(plateau):.1e}, "
            f"m = {first['to']} takes over from m = {first['from']} at t^e = {edge:.4f}")
    holds = (all(abs(l - 0.684) <= 1e-3 for l in lam + plateau) and max(lam + plateau) - min(lam + plateau) < 1e-4
             and same and first["to"] == 2 and abs(edge - 0.45) <= 0.01)
    return Outcome(text, holds, f"at t^e = 0.45 itself m = 2 is already critical: the plateau ends at t^e = "
                                f"{edge:.3f}, the paper's 0.45 to its two digits")


@claim("fig4-mode2-window", "Fig. 4 / Sec. 4.2.1", "the buckling mode m = 2 occurs in moderately thick balloons "
       "(0.45 < t^e < 0.7)", "m = 2 for 0.45 < t^e < 0.7",
       "m = 2 at t^e = 0.46, 0.55, 0.65, 0.69; window ends 0.7 ± 0.02")
def _fig4_window(ctx):
    samples = (0.46, 0.55, 0.65, 0.69)
    found = [_critical(ctx, paper.elastic_monolayer(te, asks=("stability",)), "compression", "critical_in_modes")["m"]
             for te in samples]
    upper = _switch(_traced(ctx, "fig04", "paper"), 2, 3)["te"]
    return Outcome(f"critical m = {found} at t^e = {list(samples)}; m = 3 takes over at t^e = {upper:.4f}",
                   found == [2, 2, 2, 2] and abs(upper - 0.7) <= 0.02)


@claim("fig4-higher-modes", "Fig. 4 / Sec. 4.2.1", "for thick (t^e <= 0.45) and thin (t^e >= 0.75) balloons higher "
       "modes (m > 2) are selected, strongly depending on the aspect ratio", "m > 2",
       "critical m > 2 at every sample but the plateau's edge t^e = 0.45", slow=True)
def _fig4_higher(ctx):
    samples = (0.3, 0.45, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99)
    answers = {te: ctx.stability(paper.elastic_monolayer(te, asks=("stability",)), "compression") for te in samples}
    text = ", ".join(f"t^e={te}: m={a['critical_in_modes']['m']}" + (
        f" (m={a['critical']['m']} over 1..60)" if a["critical"]["m"] != a["critical_in_modes"]["m"] else "")
        for te, a in answers.items())
    holds = (all(a["critical_in_modes"]["m"] > 2 for te, a in answers.items() if te != 0.45)
             and answers[0.45]["critical_in_modes"]["m"] == 2)
    beyond = [te for te, a in answers.items() if a["critical"]["m"] > 11]
    return Outcome(text, holds, f"t^e = 0.45 is the edge of the plateau: m = 2 there (fig4-plateau); at t^e = "
                                f"{', '.join(map(str, beyond))} a mode beyond the paper's 11 comes first")


@claim("fig4-m1-never", "Fig. 4 / Sec. 4.2.1", "the buckling mode m = 1 is not allowed independently of the "
       "thickness of the balloon", "no m = 1 bifurcation",
       "no root of the deflated m = 1 function on the paths of t^e = 0.3, 0.45, 0.6, 0.75, 0.9, 0.99")
def _fig4_m1(ctx):
    samples = (0.3, 0.45, 0.6, 0.75, 0.9, 0.99)
    roots = [_mode_root(ctx, paper.elastic_monolayer(te, asks=("stability",)), "compression", 1)["lambda_i"]
             for te in samples]
    found = [(te, r) for te, r in zip(samples, roots) if r is not None]
    traced = _traced(ctx, "fig04", "paper")
    m1 = [c for c in traced["curves"] if c["m"] == 1] + [c for c in traced["checks"] if 1 in c["new_roots"]]
    return Outcome(f"m = 1 roots at t^e = {list(samples)}: {found or 'none'}; traced over t^e = "
                   f"{traced['range'][0]}...{traced['range'][1]}: {len(m1)} m = 1 curves", not found and not m1)


# --- Section 4.2.2, Figs. 5-6: DE monolayers ---------------------------------------------------------------------
def _lambda_V(td: float, V: float) -> float:
    """λ_i^V: the inner stretch of the DE monolayer under V̄ alone (P̄ = 0), the smallest equilibrium."""
    return radial.stretch_under_voltage(V, Geometry(td, 1.0), Material())


@claim("fig6-lambda-V", "Fig. 6 / Sec. 4.2.2", "for V̄ = 0.1 the balloon expands radially to λ_i^V = 1.014 (the "
       "paper gives no t^d)", "1.014", "±0.001 (three digits), over Fig. 6's t^d", expected="differs",
       finding="λ_i^V depends on t^d: 1.014 is reached at t^d = 0.30 ± 0.01, the thick end of Fig. 6; at the t^d = 0.9 "
               "of Fig. 5, λ_i^V = 1.0020 ± 0.0001")
def _lambda_V_claim(ctx):
    at = {td: _lambda_V(td, 0.1) for td in paper.FIG6_TD}
    where = brentq(lambda td: _lambda_V(td, 0.1) - 1.014, 0.2, 0.6, xtol=1e-6)
    text = (f"t^d={min(at)}: {at[min(at)]:.4f}, t^d=0.9: {at[0.9]:.4f}, t^d={max(at)}: {at[max(at)]:.4f}; "
            f"1.014 is reached at t^d = {where:.3f}")
    holds = all(abs(v - 1.014) <= 1e-3 for v in at.values())
    finding = abs(where - 0.30) <= 0.01 and abs(at[0.9] - 1.0020) <= 1e-4
    return Outcome(text, holds, f"λ_i^V falls from {at[min(at)]:.4f} at t^d = {min(at)} to {at[0.9]:.4f} at t^d = 0.9 "
                                f"(a thicker wall carries a larger voltage at the same V̄): the paper's value holds at "
                                f"t^d = {where:.2f} only", finding)


def _snap_window(ctx, td: float, V: float) -> tuple[float, float]:
    """(λ_i at the pressure maximum, λ_i of the stiffened state it jumps to at the same pressure)."""
    snap = _limit_points(ctx, paper.de_monolayer(td, V))["snap"]
    return snap["from"], snap["to"]


SNAP_WINDOWS = ("at each wall the compression threshold and the extension path cut at the snap target, searched "
                "afresh: Fig. 6 draws traced curves, not this window")


def _no_bifurcation_during_snap(ctx, tds, beyond: bool):
    """At V̄ = 0.1: the compression threshold is a compression (P̄ < 0), and no mode bifurcates from λ_i^V up to the
    snap target (modes 1..11, or 1..60 with `beyond`: the extension path cut at the snap target, or at 0.9 of the
    Gent extensibility where the target lies closer to the lock than the stability paths go)."""
    rows, holds = [], True
    for td in tds:
        c = _critical(ctx, paper.de_monolayer(td, 0.1, "compression"), "compression")
        snap, target = _snap_window(ctx, td, 0.1)
        settings = paper.THRESHOLDS if beyond or td in paper.FIG6_SNAP_BEYOND else paper.PAPER_SEARCH
        answer = ctx.stability(paper.low_voltage_snap(td, settings), "extension")
        e = answer["critical" if beyond else "critical_in_modes"]
        rows.append(f"t^d={td}: × m={c['m']} at P̄={c['P']:.4f}; snap {snap:.3f} -> {target:.3f}, searched to "
                    f"{answer['end']:.3f}: " + ("no bifurcation" if e is None else
                                                 f"m={e['m']} at λ_i={e['lambda_i']:.4f}"))
        holds &= c["P"] < 0.0 and e is None
    return Outcome("; ".join(rows), holds)


@claim("fig5-low-voltage", "Fig. 5 / Sec. 4.2.2", "at V̄ = 0.1 the DE balloon buckles only under a critical "
       "compression (P̄ < 0) and survives the snap-through without encountering buckling",
       "no bifurcation from λ_i^V to the snap target", "modes 1..60; t^d = 0.7, 0.9, 0.98; searched up to the snap "
       "target or 0.9 of the Gent extensibility, whichever comes first (closer to the lock the impedance integration "
       "is not resolved)", computes=SNAP_WINDOWS)
def _fig5_low(ctx):
    return _no_bifurcation_during_snap(ctx, (0.7, 0.9, 0.98), beyond=True)


@claim("fig6-low-voltage-snap[m<=11]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, across Fig. 6's t^d (modes 1..11, the paper's search)", "no bifurcation",
       "t^d = 0.3, 0.5, 0.7, 0.9, 0.98; up to the snap target or 0.9 of the Gent extensibility", computes=SNAP_WINDOWS)
def _fig6_low_paper(ctx):
    return _no_bifurcation_during_snap(ctx, (0.3, 0.5, 0.7, 0.9, 0.98), beyond=False)


@claim("fig6-low-voltage-snap[m<=60]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, for the thick walls of Fig. 6 (modes up to 60)", "no bifurcation",
       "t^d = 0.3, 0.5; up to the snap target or 0.9 of the Gent extensibility",
       slow=True, computes="modes 12..60 up to the snap target of the thick walls (minutes: the inflated thick wall "
                           "is stiff and every mode needs many impedance steps); Fig. 6 searches them on its thin "
                           "walls only")
def _fig6_low_all(ctx):
    return _no_bifurcation_during_snap(ctx, (0.3, 0.5), beyond=True)


@claim("fig5-necking", "Figs. 5-6 / Sec. 4.2.2", "at V̄ = 0.3 a bifurcation in extension emerges along the path of "
       "the snap-through, after the snap-through; its critical mode is always m = 1 (necking)",
       "m = 1, λ_snap < λ_neck < snap target", "modes 1..60 at t^d = 0.9 (Fig. 5); 1..11 at t^d = 0.3 ... 0.98 (Fig. 6)",
       computes="fresh searches in extension (modes 1..11) at four walls of Fig. 6, independent of the traced curve "
                "the figure draws")
def _fig5_necking(ctx):
    rows, holds = [], True
    for td in (0.3, 0.5, 0.7, 0.9, 0.98):
        scene = paper.de_monolayer(td, 0.3) if td == paper.FIG5_TD else paper.de_monolayer(td, 0.3, "extension",
                                                                                             paper.PAPER_SEARCH)
        e = _critical(ctx, scene, "extension")
        snap, target = _snap_window(ctx, td, 0.3)
        rows.append(f"t^d={td}: m={e['m']} at λ_i={e['lambda_i']:.4f} (snap {snap:.4f}, target {target:.3f})")
        holds &= e["m"] == 1 and snap < e["lambda_i"] < target
    return Outcome("; ".join(rows), holds)


@claim("fig6-mode-by-thickness", "Fig. 6 / Sec. 4.2.2", "we can design the buckling mode in compression by properly "
       "selecting the thickness of the balloon, while m = 1 is always the critical mode in tension",
       "compression mode varies with t^d; tension m = 1", "at least three compression modes over Fig. 6's t^d at each "
       "V̄; m = 1 first in extension at every t^d at V̄ = 0.3 (the traced curves of Fig. 6)")
def _fig6_modes(ctx):
    rows, holds = [], True
    for V in paper.FIG6_VOLTAGES:
        env = _traced(ctx, "fig06", (V, "compression"))["envelope"]
        modes = sorted({e["m"] for e in env})
        rows.append(f"V̄={V}: compression m = {modes} over t^d = {paper.FIG6_RANGE[0]}..{paper.FIG6_RANGE[1]}")
        holds &= len(modes) >= 3
    tension = _traced(ctx, "fig06", (0.3, "extension"))
    covered = [e["td"] for e in tension["envelope"]]
    rows.append(f"V̄=0.3: extension m = {sorted({e['m'] for e in tension['envelope']})} from t^d = {min(covered):.2f} "
                f"to {max(covered):.2f}; modes 2..11 first at the checks: {tension['beyond_first'] or 'never'}")
    holds &= ({e["m"] for e in tension["envelope"]} == {1} and not tension["beyond_first"]
              and min(covered) <= paper.FIG6_RANGE[0] and max(covered) >= paper.FIG6_RANGE[1])
    return Outcome("; ".join(rows), holds)


# --- Section 4.2.3, Figs. 7-8: bilayers ------------------------------------------------------------------------------
def _bilayer(te, P, reading="passive-coating"):
    return paper.voltage_controlled_bilayer(te, P, reading)


@claim("fig7-snap-voltage-falls", "Fig. 7",
       "as the pressure increases, the critical voltage required to trigger the snap-through decreases",
       "V_snap(P̄=0.06) < V_snap(P̄=0)", "ordering, for t^e = 1, 0.95, 0.85")
def _snap_voltage_falls(ctx):
    rows, holds = [], True
    for te in paper.FIG7_BALLOONS.values():
        V0, V6 = (_limit_points(ctx, _bilayer(te, P))["limit_points"][0]["V"] for P in paper.FIG7_PRESSURES)
        rows.append(f"t^e={te}: {V0:.4f} -> {V6:.4f}")
        holds &= V6 < V0
    return Outcome("; ".join(rows), holds)


@claim("fig7-snap-voltage-rises-with-coating", "Fig. 7",
       "a larger voltage is required to activate the snap-through in balloons with a thick elastic layer",
       "V_snap(0.85) > V_snap(0.95) > V_snap(1)", "ordering at P̄ = 0, μ^e/μ^d = 10")
def _snap_voltage_coating(ctx):
    V = {te: _limit_points(ctx, _bilayer(te, 0.0))["limit_points"][0]["V"] for te in paper.FIG7_BALLOONS.values()}
    return Outcome(", ".join(f"t^e={te}: V̄={v:.4f}" for te, v in V.items()), V[0.85] > V[0.95] > V[1.0])


@claim("fig7-snap-always", "Fig. 7 / Sec. 4.2.3", "the snap-through instability always exists in bi-layered balloons, "
       "which is independent of the thickness of the elastic layer", "a voltage maximum for every t^e",
       "a maximum of V̄(λ_i) for t^e = 0.85, 0.86, ... 1 and log10(μ^e/μ^d) = -1 ... 1 (Fig. 7's ranges), P̄ = 0 and 0.06",
       computes="the limit points on a grid of coatings wider than the three balloons drawn")
def _snap_always(ctx):
    tes = np.round(np.arange(0.85, 1.0 + 1e-9, 0.01), 4)
    missing, count, V_range = [], 0, [math.inf, -math.inf]
    for P in paper.FIG7_PRESSURES:
        for log_mu in paper.FIG7_LOG_MU:
            for te in tes:
                scene = paper.voltage_controlled_bilayer(float(te), P, "passive-coating", 10.0 ** log_mu)
                peaks = [p for p in ctx.memo("limit-points", scene.part("geometry", "material", "loading"),
                                             lambda s=scene: pipeline.limit_points(s))["limit_points"]
                         if p["kind"] == "maximum"]
                count += 1
                if peaks:
                    V_range = [min(V_range[0], peaks[0]["V"]), max(V_range[1], peaks[0]["V"])]
                else:
                    missing.append((P, log_mu, float(te)))
    return Outcome(f"{count - len(missing)} of {count} bilayers have a voltage maximum (V̄_max from {V_range[0]:.3f} "
                   f"to {V_range[1]:.3f}); without: {missing or 'none'}", not missing)


def _necking_on_voltage_path(ctx, te, P, reading):
    """(the first m = 1 root, the voltage maximum) along the voltage-controlled path of Fig. 7."""
    scene = _bilayer(te, P, reading)
    return _mode_root(ctx, scene, "extension", 1), _limit_points(ctx, scene)["limit_points"][0]


@claim("fig7-necking-te1-at-snap", "Fig. 7 / Sec. 4.2.3", "for t^e = 1 (balloon A) necking occurs with the "
       "snap-through at P̄ = 0, the thresholds of the two instabilities being very close",
       "m = 1 root next to the snap-through", "|λ_neck - λ_snap| < 1e-3 at P̄ = 0 (the plot's resolution)")
def _fig7_te1(ctx):
    neck, snap = _necking_on_voltage_path(ctx, 1.0, 0.0, "grounded-interface")
    return Outcome(f"P̄=0: necking λ_i={neck['lambda_i']:.5f} (V̄={neck['V']:.7f}), snap λ_i={snap['lambda_i']:.5f} "
                   f"(V̄={snap['V']:.7f})", neck["lambda_i"] is not None and
                   abs(neck["lambda_i"] - snap["lambda_i"]) < 1e-3, "no coating: both electrical readings coincide")


@claim("fig7-necking-te1-close-at-0.06", "Fig. 7 / Sec. 4.2.3", "for t^e = 1 the thresholds of the snap-through and "
       "of necking are very close, also at P̄ = 0.06", "m = 1 root next to the snap-through",
       "|λ_neck - λ_snap| < 1e-3 (the same resolution as at P̄ = 0)", expected="differs",
       finding="at P̄ = 0.06 necking follows the snap-through at a distance λ_neck - λ_snap = 0.076 ± 0.005 in λ_i "
               "(5% of λ_i), not within plotting resolution")
def _fig7_te1_06(ctx):
    neck, snap = _necking_on_voltage_path(ctx, 1.0, 0.06, "grounded-interface")
    gap = neck["lambda_i"] - snap["lambda_i"]
    return Outcome(f"P̄=0.06: necking λ_i={neck['lambda_i']:.5f} (V̄={neck['V']:.6f}), snap λ_i={snap['lambda_i']:.5f} "
                   f"(V̄={snap['V']:.6f})", abs(gap) < 1e-3,
                   f"λ_neck - λ_snap = {gap:+.4f} ({100 * gap / snap['lambda_i']:.1f}% of λ_i); the paper's words "
                   "('very close') give no tolerance that would cover it while keeping P̄ = 0's coincidence distinct",
                   abs(gap - 0.076) <= 0.005)


@claim("fig7-necking-te1-after-snap", "Fig. 7 / Sec. 4.2.3", "for t^e = 1 a bifurcation in tension (necking) occurs "
       "after the snap-through instability is triggered, at P̄ = 0 and 0.06", "λ_neck > λ_snap", "strict ordering",
       expected="differs",
       finding="at P̄ = 0 the m = 1 root precedes the voltage maximum by (1.9 ± 0.2)e-4 in λ_i and less than 1e-6 in "
               "V̄ (they coincide to plotting accuracy); at P̄ = 0.06 it follows it")
def _fig7_te1_order(ctx):
    gaps = {}
    for P in paper.FIG7_PRESSURES:
        neck, snap = _necking_on_voltage_path(ctx, 1.0, P, "grounded-interface")
        gaps[P] = (neck["lambda_i"] - snap["lambda_i"], neck["V"] - snap["V"])
    text = "; ".join(f"P̄={P}: λ_neck - λ_snap = {g:+.2e} (ΔV̄ = {dV:+.1e})" for P, (g, dV) in gaps.items())
    (g0, dV0), (g6, _) = gaps[0.0], gaps[0.06]
    return Outcome(text, g0 > 0 and g6 > 0,
                   f"at P̄ = 0 the m = 1 root comes {abs(g0):.1e} in λ_i before the maximum ({abs(dV0):.0e} in V̄), "
                   "confirmed by determinant shooting (docs/reproduction.md): the paper's 'very close'",
                   -2.1e-4 <= g0 <= -1.7e-4 and abs(dV0) < 1e-6 and g6 > 0)


def _m1_suppressed(ctx, reading):
    found = {}
    for P in paper.FIG7_PRESSURES:
        for te in (0.95, 0.85):
            found[(P, te)] = _necking_on_voltage_path(ctx, te, P, reading)
    return found


@claim("fig7-necking-suppressed[passive-coating]", "Fig. 7 / Sec. 4.2.3", "covering the DE balloon with an elastic "
       "layer (t^e = 0.95, 0.85, μ^e/μ^d = 10) suppresses the bifurcation in tension at P̄ = 0 and 0.06 "
       "(passive-coating reading)", "no necking", "no m = 1 root on the V̄-path")
def _suppressed_passive(ctx):
    found = _m1_suppressed(ctx, "passive-coating")
    return Outcome("; ".join(f"P̄={P}, t^e={te}: " + ("no m = 1 root" if n["lambda_i"] is None else
                                                     f"m = 1 at λ_i={n['lambda_i']:.4f}")
                             for (P, te), (n, _) in found.items()),
                   all(n["lambda_i"] is None for n, _ in found.values()))


@claim("fig7-necking-suppressed[grounded-interface]", "Fig. 7 / Sec. 4.2.3", "covering the DE balloon with an elastic "
       "layer (t^e = 0.95, 0.85, μ^e/μ^d = 10) suppresses the bifurcation in tension at P̄ = 0 and 0.06 "
       "(grounded-interface reading)", "no necking", "no m = 1 root on the V̄-path", expected="differs",
       finding="with the interface electrode grounded in the increment an m = 1 root sits within 0.05 in λ_i of the "
               "voltage maximum for every coating: the coating suppresses nothing in this reading")
def _suppressed_grounded(ctx):
    found = _m1_suppressed(ctx, "grounded-interface")
    text = "; ".join(f"P̄={P}, t^e={te}: " + ("no m = 1 root" if n["lambda_i"] is None else
                                             f"m = 1 at λ_i={n['lambda_i']:.4f} (snap {s['lambda_i']:.4f})")
                     for (P, te), (n, s) in found.items())
    near = all(n["lambda_i"] is not None and abs(n["lambda_i"] - s["lambda_i"]) < 0.05 for n, s in found.values())
    return Outcome(text, all(n["lambda_i"] is None for n, _ in found.values()),
                   "the statement holds in the passive-coating reading (fig7-necking-suppressed[passive-coating])", near)


def _critical_te(ctx, mu_ratio, P, reading="passive-coating"):
    """t^e_c at mu^e/mu^d and P̄: a point of Fig. 7's traced curve (passive coating), else the pipeline's turn."""
    if reading == "passive-coating":
        points = _traced(ctx, "fig07", P)["points"]
        match = [p["te"] for p in points if math.isclose(p["mu_ratio"], mu_ratio, rel_tol=1e-9)]
        if match:
            return match[0]
    return pipeline.critical_coating(paper.BILAYER_TD, mu_ratio, P, reading, ctx.store)


@claim("fig7-critical-te[passive-coating]", "Fig. 7 / Sec. 4.2.3", "for μ^e = μ^d at P̄ = 0 the necking is suppressed "
       "for t^e < 0.976 (passive-coating reading)", "0.976", "±0.001 (read off the phase diagram)")
def _fig7_te_c_passive(ctx):
    te_c = _critical_te(ctx, 1.0, 0.0)
    return Outcome(f"t^e_c = {te_c:.5f}", abs(te_c - 0.976) <= 1e-3)


@claim("fig7-critical-te[grounded-interface]", "Fig. 7 / Sec. 4.2.3", "for μ^e = μ^d at P̄ = 0 the necking is "
       "suppressed for t^e < 0.976 (grounded-interface reading)", "0.976", "±0.001", expected="differs",
       finding="in this reading the largest m = 1 bifurcation function along the path is positive for every t^e in "
               "[0.9, 1): there is no critical coating",
       computes="the grounded-interface reading has no phase boundary to draw in Fig. 7")
def _fig7_te_c_grounded(ctx):
    from reproduction.physics import thresholds

    margins = {te: ctx.memo("necking-margin", {"te": te, "td": 0.9, "mu": 1.0, "P": 0.0, "reading": "grounded"},
                            lambda te=te: thresholds.necking_margin(te, 0.9, 1.0, 0.0, "grounded-interface"))
               for te in (0.9, 0.95, 0.97, 0.99)}
    te_c = _critical_te(ctx, 1.0, 0.0, "grounded-interface")
    text = ", ".join(f"t^e={te}: margin {m:+.2e}" for te, m in margins.items()) + f"; t^e_c = {te_c}"
    return Outcome(text, te_c is not None and abs(te_c - 0.976) <= 1e-3,
                   f"the margin stays positive (smallest {min(margins.values()):.2e}): an m = 1 root exists next to "
                   "both voltage limit points at every t^e", te_c is None and min(margins.values()) > 0)


@claim("fig7-critical-thickness-pressure", "Fig. 7 / Sec. 4.2.3", "as the internal pressure increases, the critical "
       "thickness of the elastic layer required to suppress necking decreases (passive-coating reading)",
       "1 - t^e_c(P̄ = 0.06) < 1 - t^e_c(P̄ = 0)", "ordering at μ^e/μ^d = 1 and 10")
def _fig7_pressure(ctx):
    te = {(mu, P): _critical_te(ctx, mu, P) for mu in (1.0, 10.0) for P in paper.FIG7_PRESSURES}
    text = ", ".join(f"μ^e/μ^d={mu:g}, P̄={P:g}: t^e_c={v:.5f}" for (mu, P), v in te.items())
    return Outcome(text, te[(1.0, 0.06)] > te[(1.0, 0.0)] and te[(10.0, 0.06)] > te[(10.0, 0.0)],
                   "the critical t^e rises with P̄: the coating may be thinner")


@claim("fig7-critical-thickness-stiffness", "Fig. 7 / Sec. 4.2.3", "as the stiffness of the elastic layer increases "
       "(μ^e = 10 μ^d), the critical thickness of the elastic layer required to suppress necking decreases",
       "1 - t^e_c(μ^e/μ^d = 10) < 1 - t^e_c(1)", "ordering, beyond the 1e-5 resolution, at P̄ = 0 and 0.06",
       expected="differs",
       finding="passive-coating reading: at P̄ = 0 t^e_c varies by less than 2e-4 over μ^e/μ^d = 0.1 ... 10, and at "
               "P̄ = 0.06 it falls by more than 2e-3 from μ^e = μ^d to 10 μ^d: a stiffer coating needs a slightly "
               "thicker one")
def _fig7_stiffness(ctx):
    mus = [10.0 ** x for x in paper.FIG7_LOG_MU]
    te = {(mu, P): _critical_te(ctx, mu, P) for mu in mus for P in paper.FIG7_PRESSURES}
    text = ", ".join(f"μ^e/μ^d={mu:.3g}, P̄={P:g}: t^e_c={v:.5f}" for (mu, P), v in te.items())
    spread0 = max(te[(mu, 0.0)] for mu in mus) - min(te[(mu, 0.0)] for mu in mus)
    drop = te[(1.0, 0.06)] - te[(10.0, 0.06)]
    holds = te[(10.0, 0.0)] > te[(1.0, 0.0)] + 1e-5 and te[(10.0, 0.06)] > te[(1.0, 0.06)] + 1e-5
    return Outcome(text, holds,
                   f"at P̄ = 0 t^e_c spans {spread0:.1e} over μ^e/μ^d = 0.1 ... 10; at P̄ = 0.06 it falls by {drop:.4f} "
                   "from μ^e = μ^d to 10 μ^d.  The suppression in this reading comes from the coating's electrical "
                   "condition (a grounded dielectric over the outer electrode), not from its stiffness; the "
                   "grounded-interface reading has no critical t^e at all",
                   spread0 < 2e-4 and drop > 2e-3)


def _fig8_modes(ctx, reading):
    return {te: _critical(ctx, paper.pressure_controlled_bilayer(te, reading), "compression") for te in paper.FIG8_TE}


for _reading in paper.READINGS:
    def _fig8(ctx, _r=_reading):
        c = _fig8_modes(ctx, _r)
        text = ", ".join(f"t^e={te}: m={p['m']} at λ_i={p['lambda_i']:.4f}, P̄={p['P']:.4f}" for te, p in c.items())
        return Outcome(text, c[0.95]["m"] == 5 and c[1.0]["m"] == 5 and c[0.9]["m"] % 2 == 0)

    claim(f"fig8-modes[{_reading}]", "Fig. 8 / Sec. 5", "at V̄ = 0.3, t^d = 0.9, μ^e/μ^d = 10 the critical "
          f"compression mode is m = 5 for t^e = 0.95 and 1, an even mode for t^e = 0.9 ({_reading} reading)",
          "m = 5, 5, even", "exact modes, searched over 1..60")(_fig8)


@claim("fig8-coating-lowers-buckling-risk", "Fig. 8 / Sec. 4.2.3", "the presence of the elastic layer decreases the "
       "risk of buckling (a larger compression is needed)", "P_c(0.9) < P_c(0.95) < P_c(1) < 0", "ordering, both readings",
       slow=True)
def _fig8_risk(ctx):
    rows, holds = [], True
    for reading in paper.READINGS:
        c = _fig8_modes(ctx, reading)
        rows.append(f"{reading}: " + ", ".join(f"{te}: {p['P']:.4f}" for te, p in c.items()))
        holds &= c[0.9]["P"] < c[0.95]["P"] < c[1.0]["P"] < 0.0
    return Outcome("; ".join(rows), holds)


@claim("fig8-necking-suppressed", "Fig. 8 / Sec. 4.2.3", "under pressure control at V̄ = 0.3 (t^d = 0.9, "
       "μ^e/μ^d = 10) the monolayer (t^e = 1) necks and the elastic layer (t^e = 0.95, 0.9) suppresses the necking",
       "■ only for t^e = 1", "first bifurcation in extension over modes 1..60, both readings", slow=True)
def _fig8_necking(ctx):
    rows, holds = [], True
    for reading in paper.READINGS:
        found = {te: _critical(ctx, paper.pressure_controlled_bilayer(te, reading), "extension") for te in paper.FIG8_TE}
        rows.append(f"{reading}: " + ", ".join(f"t^e={te}: " + ("none" if e is None else
                                                               f"m={e['m']} at {e['lambda_i']:.4f}")
                                               for te, e in found.items()))
        holds &= found[0.9] is None and found[0.95] is None and found[1.0] is not None and found[1.0]["m"] == 1
    return Outcome("; ".join(rows), holds)


def _survives(ctx, reading):
    rows, holds, finding = [], True, True
    for P in paper.FIG7_PRESSURES:
        for te in (0.95, 0.85):
            scene = _bilayer(te, P, reading)
            first = ctx.stability(scene, "extension")["critical"]
            snap = _limit_points(ctx, scene)["limit_points"][0]
            rows.append(f"P̄={P}, t^e={te}: " + ("none" if first is None else
                        f"m={first['m']} at λ_i={first['lambda_i']:.4f}, V̄={first['V']:.4f}")
                        + f" (snap {snap['lambda_i']:.4f})")
            holds &= first is None or first["lambda_i"] > snap["lambda_i"]
            finding &= first is not None and first["m"] == 11 and first["lambda_i"] < snap["lambda_i"]
    return Outcome("; ".join(rows), holds, "the DE layer, compressed by its Maxwell stress under the stiff coating, "
                                           "wrinkles first, at m = 11, the top of the paper's search (modes beyond it "
                                           "may come earlier still)", finding)


for _reading in paper.READINGS:
    claim(f"fig7-survives-snap[{_reading}]", "Fig. 7 / Sec. 4.2.3",
          "with the elastic layer (t^e = 0.95, 0.85, μ^e/μ^d = 10) the structure can survive the snap-through and "
          f"achieve large deformation (no bifurcation of modes 1..11 before the snap-through; {_reading} reading)",
          "no bifurcation before the voltage maximum", "first bifurcation over m = 1..11 along the V̄-path",
          expected="differs", slow=True,
          finding="necking (m = 1) is suppressed in the passive-coating reading, but the wrinkling mode m = 11 bifurcates "
                  "before the voltage maximum in both readings, at P̄ = 0 and 0.06, t^e = 0.95 and 0.85")(
        lambda ctx, _r=_reading: _survives(ctx, _r))


# --- Section 5.3, Figs. 9-13: post-buckling by finite elements (delta A = +-1e-5) ---------------------------------
def _fem_analysis():
    from reproduction.fem.axisymmetric import analysis
    return analysis


def _curves_gap(plus, minus, grid):
    analysis = _fem_analysis()
    return np.abs(analysis.pressure_at(plus.result, grid) - analysis.pressure_at(minus.result, grid))


def _compression_runs(ctx, te):
    """{signed delta A: BranchRun} of Fig. 9's branches of t^e, and the impedance threshold."""
    runs = {}
    for scene in paper.compression_branches(te, ctx.mesh):
        runs.update(ctx.branches(scene, "compression"))
    return runs, pipeline.critical_of(paper.compression_branches(te, ctx.mesh)[0], "compression", ctx.store)


@claim("fig9-odd-pitchfork", "Fig. 9 / Sec. 5.3", "for t^e = 0.95 and 1 the buckling mode is m = 5, the diagram is "
       "symmetric under δA -> -δA and the bifurcation is a subcritical pitchfork, in good agreement with the "
       "theoretical threshold", "m = 5, symmetric, subcritical",
       "branches equal to 5e-4 in P̄ for 0.01 <= A <= 0.1; a limit point on each; departure within 1%", slow=True, finite_elements=True)
def _odd_pitchfork(ctx):
    analysis = _fem_analysis()
    rows, holds = [], True
    for te in (0.95, 1.0):
        runs, critical = _compression_runs(ctx, te)
        plus, minus = runs[paper.DELTA_A], runs[-paper.DELTA_A]
        gap = float(np.max(_curves_gap(plus, minus, np.linspace(0.01, 0.1, 10))))
        folds = all(r.result.branch.events("fold") for r in (plus, minus))
        off = max(abs(analysis.departure(r.result) / critical["P"] - 1) for r in (plus, minus))
        rows.append(f"t^e={te}: m={critical['m']}, |ΔP̄(A)| <= {gap:.1e}, limit point: {folds}, "
                    f"departure {100 * off:.2f}% from P̄_c={critical['P']:.5f}")
        holds &= critical["m"] == 5 and gap < 5e-4 and folds and off < 1e-2
    return Outcome("; ".join(rows) + f" ({ctx.mesh} mesh)", holds)


@claim("fig9-even-transcritical", "Fig. 9 / Sec. 5.3", "for t^e = 0.9 the buckling mode is even, not symmetric under "
       "δA -> -δA, and the bifurcation is transcritical, in good agreement with the theoretical threshold",
       "even m, two different branches",
       "branches differ by > 0.01 in P̄ for 0.02 <= A <= 0.1; zero-imperfection threshold (Koiter's law fitted to "
       "the limit points of the -δA side) within 1%", slow=True, finite_elements=True)
def _even_transcritical(ctx):
    analysis = _fem_analysis()
    runs, critical = _compression_runs(ctx, 0.9)
    plus, minus = runs[paper.DELTA_A], runs[-paper.DELTA_A]
    gap = float(np.min(_curves_gap(plus, minus, np.linspace(0.02, 0.1, 9))))
    offsets = [analysis.departure(r.result) / critical["P"] - 1 for r in (plus, minus)]
    koiter = [run for scene in paper.koiter_scenes(ctx.mesh) for run in ctx.branches(scene, "compression").values()]
    fit = analysis.koiter_fit(koiter, "transcritical")["fit"]
    off = fit.P_c / critical["P"] - 1
    return Outcome(f"m={critical['m']}, min |ΔP̄(A)| = {gap:.3f}; Koiter fit of {len(koiter)} limit points: "
                   f"P̄_c = {fit.P_c:.5f} ({100 * off:+.2f}% from the impedance {critical['P']:.5f}), intrinsic "
                   f"imperfection {fit.eps:.1e}, fit residual {fit.residual:.0e}; departures at δA = ±1e-5: "
                   f"{100 * offsets[0]:+.2f}% / {100 * offsets[1]:+.2f}% ({ctx.mesh} mesh)",
                   critical["m"] % 2 == 0 and gap > 0.01 and abs(off) < 1e-2 and fit.residual < 1e-4)


@claim("fig9-normal-forms", "Fig. 9 / Sec. 5.3", "for t^e = 0.95 and 1 the bifurcation is a subcritical pitchfork, "
       "for t^e = 0.9 it becomes transcritical", "0.95, 1: subcritical pitchfork; 0.9: transcritical",
       "the kind from Koiter's coefficients of the FE energy at the FE bifurcation (cubic a3, quartic b4); the "
       "imperfect limit points they predict (with the imperfection's force on the mode) within 10% of those of the "
       "±δA runs (odd modes) and of Koiter's law fitted to five runs (t^e = 0.9)", slow=True, finite_elements=True)
def _normal_forms(ctx):
    from reproduction.studies import postbuckling as fem_postbuckling

    analysis = _fem_analysis()
    rows, holds = [], True
    for te, expected in ((0.9, "transcritical"), (0.95, "pitchfork-subcritical"), (1.0, "pitchfork-subcritical")):
        runs, critical = _compression_runs(ctx, te)
        law = fem_postbuckling.normal_form(paper.compression_branches(te, ctx.mesh)[0], "compression", critical,
                                           ctx.store)
        form = law["normal_form"]
        if te == 0.9:
            koiter = [run for scene in paper.koiter_scenes(ctx.mesh) for run in ctx.branches(scene, "compression").values()]
            measured = analysis.koiter_fit(koiter, "transcritical")["fit"].C
            ratio = law["C"] / measured
            rows.append(f"t^e={te}: {law['kind']} (m = {law['m']}, a3 = {form['a3']:.3g}, b4 = {form['b4']:.3g}), "
                        f"C = {law['C']:.3f} against {measured:.3f} fitted to the limit points")
        else:
            rise = law["C"] * paper.DELTA_A ** law["exponent"]  # the limit points come before P̄_c
            measured = [analysis.limit_point(runs[d].result) - law["P"] for d in (paper.DELTA_A, -paper.DELTA_A)]
            ratio = max(measured, key=lambda x: abs(x / rise - 1)) / rise
            rows.append(f"t^e={te}: {law['kind']} (m = {law['m']}, |a3/b4| = {abs(form['a3'] / form['b4']):.1e}, b4 = "
                        f"{form['b4']:.3g}), limit points P̄_s - P̄_c = {measured[0]:.3g}, {measured[1]:.3g} against "
                        f"{rise:.3g} predicted")
        holds &= law["kind"] == expected and abs(ratio - 1) < 0.1
    return Outcome("; ".join(rows) + f" ({ctx.mesh} mesh)", holds)


@claim("fig10-protrusion-and-pole-contact", "Fig. 10 / Sec. 5.3", "for t^e = 0.9 one branch forms a protrusion along "
       "the equatorial line, on the other the two poles collapse until the shell reaches a self-contacting "
       "configuration", "equatorial protrusion; poles in contact",
       "largest outer radius within 3° of the equator at A ≈ 0.12; inner poles closer than 0.02 R_o (no contact in the "
       "model)", slow=True, finite_elements=True)
def _even_mode_shapes(ctx):
    runs, _ = _compression_runs(ctx, 0.9)
    plus, minus = runs[paper.DELTA_A], runs[-paper.DELTA_A]
    at = _fem_analysis().bulge_angle(plus, 0.12)
    bulge = at["theta_deg"]
    end = minus.result.branch[-1]
    gap_min = paper.postbuckling_scene(0.9).postbuckling.pole_gap_min
    return Outcome(f"+δA: outer surface furthest from the centre at Θ = {bulge:.1f}° (A = {at['A']:.2f}); -δA: inner poles "
                   f"{end.data['pole_gap']:.3f} R_o apart at A = {end.data['A']:.2f}, P̄ = {end.p:.3f} ({ctx.mesh} mesh)",
                   abs(bulge - 90.0) < 3.0 and end.data["pole_gap"] < gap_min)


@claim("fig11-dimple-near-a-pole", "Fig. 11 / Sec. 5.3", "if t^e = 0.95, 1 the bifurcation diagram is symmetric, and we "
       "observe the formation of a dimple close to one of the poles", "a dimple near one pole",
       "the outer surface's deepest point within 35° of a pole at the branch point nearest A = 0.28", slow=True, finite_elements=True)
def _dimple(ctx):
    rows, holds = [], True
    for te in (0.95, 1.0):
        runs, _ = _compression_runs(ctx, te)
        plus = runs[paper.DELTA_A]
        A = plus.result.branch.column("A")
        k = _fem_analysis().nearest(plus.result, 0.28)
        theta, r = plus.problem.surface_radius(plus.result.branch.state(k))
        deepest = float(np.degrees(theta[int(np.argmin(r))]))
        from_pole = min(deepest, 180.0 - deepest)
        rows.append(f"t^e={te}: deepest point at Θ = {deepest:.1f}° ({from_pole:.1f}° from a pole, A = {A[k]:.2f})")
        holds &= from_pole < 35.0
    return Outcome("; ".join(rows) + f" ({ctx.mesh} mesh)", holds)


@claim("fig12-only-monolayer-necks", "Figs. 12-13 / Sec. 5.3", "in extension only the DE balloon (t^e = 1) undergoes "
       "necking, a bifurcation beyond the snap-through threshold, with a progressive thinning of the dielectric "
       "elastomer", "t^e = 1 necks, t^e = 0.95 does not",
       "departure within 1%; thinning monotone; t^e = 0.95: no bifurcation detected up to λ_i = 1.9 on the perfect "
       "mesh, inner stretches equal to 1e-3", slow=True, finite_elements=True)
def _only_monolayer_necks(ctx):
    analysis = _fem_analysis()
    scene = paper.postbuckling_scene(1.0, "extension", ctx.mesh)
    runs = ctx.branches(scene, "extension")
    critical = pipeline.critical_of(scene, "extension", ctx.store)
    plus = runs[paper.DELTA_A]
    off = analysis.departure(plus.result) / critical["P"] - 1
    after_fold = plus.result.branch.events("fold")[0].p > critical["P"]
    A = plus.result.branch.column("A")
    ratio = (plus.result.branch.column("thickness_min") / plus.result.branch.column("thickness_max"))[A > 1e-2]
    thinning = bool(np.all(np.diff(ratio) < 0))
    (coated,) = ctx.answers(paper.coated_extension(ctx.mesh))["fem"].values()
    spread = max(p["lambda_i_max"] - p["lambda_i_min"] for p in coated["points"])
    reach = max(p["lambda_bar"] for p in coated["points"])
    return Outcome(f"t^e=1: m={critical['m']}, departure {100 * off:+.2f}% from P̄_c={critical['P']:.5f}, after the "
                   f"snap-through fold: {after_fold}, thickness ratio {ratio[0]:.2f} -> {ratio[-1]:.2f} (monotone: "
                   f"{thinning}); t^e=0.95: {len(coated['bifurcations'])} bifurcations up to λ̄_i = {reach:.2f} "
                   f"({coated['status']}), inner stretch spread <= {spread:.1e} ({ctx.mesh} mesh)",
                   critical["m"] == 1 and abs(off) < 1e-2 and after_fold and thinning and ratio[-1] < 0.85
                   and not coated["bifurcations"] and reach >= paper.COATED_EXTENSION_LAMBDA - 0.02 and spread < 1e-3)


@claim("fig12-symmetric-pitchfork", "Fig. 12 / Sec. 5.3", "the bifurcation in extension is symmetric with respect to "
       "the P̄-axis, exhibiting a pitchfork bifurcation", "P̄(A) the same for ±δA",
       "branches equal to 5e-4 in P̄ for 0.01 <= A <= 0.1", slow=True, finite_elements=True)
def _extension_symmetry(ctx):
    runs = ctx.branches(paper.postbuckling_scene(1.0, "extension", ctx.mesh), "extension")
    gap = float(np.max(_curves_gap(runs[paper.DELTA_A], runs[-paper.DELTA_A], np.linspace(0.01, 0.1, 10))))
    return Outcome(f"|ΔP̄(A)| <= {gap:.1e} between the ±δA branches of t^e = 1 in extension ({ctx.mesh} mesh)",
                   gap < 5e-4)
