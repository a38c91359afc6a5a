"""Sec. 4.2.2, Figs. 5-6: the marginal stability of dielectric-elastomer monolayers under pressure at fixed
voltage: the stretch under voltage alone, no bifurcation during the snap-through at V̄ = 0.1, necking (m = 1)
after it at V̄ = 0.3, and the compression mode chosen by the thickness."""

from __future__ import annotations

from scipy.optimize import brentq

from reproduction import paper, pipeline
from reproduction.paper.claims.common import Outcome, claim, first_bifurcation, traced
from reproduction.physics import radial
from reproduction.scene import Geometry, Material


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
    snap = pipeline.limit_points_answer(paper.de_monolayer(td, V))["snap"]
    return snap["from"], snap["to"]


SNAP_WINDOWS = ("at each wall the compression threshold and the extension path cut at the snap target, searched "
                "afresh: Fig. 6 draws traced curves, not this window")


def _snap_scenes(tds, beyond: bool) -> list:
    """The scenes `_no_bifurcation_during_snap` reads: the compression threshold and the window up to the snap target
    at each wall."""
    return [scene for td in tds for scene in (
        paper.de_monolayer(td, 0.1, "compression"),
        paper.low_voltage_snap(td, paper.THRESHOLDS if beyond or td in paper.FIG6_SNAP_BEYOND else paper.PAPER_SEARCH))]


def _no_bifurcation_during_snap(ctx, tds, beyond: bool):
    """At V̄ = 0.1: the compression threshold is a compression (P̄ < 0), and no mode bifurcates from λ_i^V up to the
    snap target (modes 1..11, or 1..60 with `beyond`: the extension path cut at the snap target, or at 0.9 of the
    Gent extensibility where the target lies closer to the lock than the stability paths go)."""
    rows, holds = [], True
    scenes = _snap_scenes(tds, beyond)
    for td, compression, window in zip(tds, scenes[::2], scenes[1::2]):
        c = first_bifurcation(ctx, compression, "compression")
        snap, target = _snap_window(ctx, td, 0.1)
        answer = ctx.stability(window, "extension")
        e = answer["critical" if beyond else "critical_in_modes"]
        rows.append(f"t^d={td}: × m={c['m']} at P̄={c['P']:.4f}; snap {snap:.3f} -> {target:.3f}, searched to "
                    f"{answer['end']:.3f}: " + ("no bifurcation" if e is None else
                                                 f"m={e['m']} at λ_i={e['lambda_i']:.4f}"))
        holds &= c["P"] < 0.0 and e is None
    return Outcome("; ".join(rows), holds)


#: The walls of the low-voltage snap windows searched over modes 1..60: Fig. 5's thin walls, Fig. 6's thick ones.
FIG5_LOW_TD, FIG6_THICK_TD = (0.7, 0.9, 0.98), (0.3, 0.5)


@claim("fig5-low-voltage", "Fig. 5 / Sec. 4.2.2", "at V̄ = 0.1 the DE balloon buckles only under a critical "
       "compression (P̄ < 0) and survives the snap-through without encountering buckling",
       "no bifurcation from λ_i^V to the snap target", "modes 1..60; t^d = 0.7, 0.9, 0.98; searched up to the snap "
       "target or 0.9 of the Gent extensibility, whichever comes first (closer to the lock the impedance integration "
       "is not resolved)", computes=SNAP_WINDOWS, scenes=lambda mesh: _snap_scenes(FIG5_LOW_TD, True))
def _fig5_low(ctx):
    return _no_bifurcation_during_snap(ctx, FIG5_LOW_TD, beyond=True)


@claim("fig6-low-voltage-snap[m<=11]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, across Fig. 6's t^d (modes 1..11, the paper's search)", "no bifurcation",
       "t^d = 0.3, 0.5, 0.7, 0.9, 0.98; up to the snap target or 0.9 of the Gent extensibility", computes=SNAP_WINDOWS,
       scenes=lambda mesh: _snap_scenes(paper.FIG6_SAMPLES, False))
def _fig6_low_paper(ctx):
    return _no_bifurcation_during_snap(ctx, paper.FIG6_SAMPLES, beyond=False)


@claim("fig6-low-voltage-snap[m<=60]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, for the thick walls of Fig. 6 (modes up to 60)", "no bifurcation",
       "t^d = 0.3, 0.5; up to the snap target or 0.9 of the Gent extensibility",
       slow=True, computes="modes 12..60 up to the snap target of the thick walls (minutes: the inflated thick wall "
                           "is stiff and every mode needs many impedance steps); Fig. 6 searches them on its thin "
                           "walls only", scenes=lambda mesh: _snap_scenes(FIG6_THICK_TD, True))
def _fig6_low_all(ctx):
    return _no_bifurcation_during_snap(ctx, FIG6_THICK_TD, beyond=True)


def _necking_scenes() -> list:
    """At V̄ = 0.3 at each wall of `FIG6_SAMPLES`: Fig. 5's scene at its t^d, else the search in extension over the
    paper's modes."""
    return [paper.de_monolayer(td, 0.3) if td == paper.FIG5_TD else
            paper.de_monolayer(td, 0.3, "extension", paper.PAPER_SEARCH) for td in paper.FIG6_SAMPLES]


@claim("fig5-necking", "Figs. 5-6 / Sec. 4.2.2", "at V̄ = 0.3 a bifurcation in extension emerges along the path of "
       "the snap-through, after the snap-through; its critical mode is always m = 1 (necking)",
       "m = 1, λ_snap < λ_neck < snap target",
       "modes 1..60 at t^d = 0.9 (Fig. 5); 1..11 at t^d = 0.3 ... 0.98 (Fig. 6)",
       computes="fresh searches in extension (modes 1..11) at four walls of Fig. 6, independent of the traced curve "
                "the figure draws", scenes=lambda mesh: _necking_scenes())
def _fig5_necking(ctx):
    rows, holds = [], True
    for td, scene in zip(paper.FIG6_SAMPLES, _necking_scenes()):
        e = first_bifurcation(ctx, scene, "extension")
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
        env = traced(ctx, "fig06", (V, "compression"))["envelope"]
        modes = sorted({e["m"] for e in env})
        rows.append(f"V̄={V}: compression m = {modes} over t^d = {paper.FIG6_RANGE[0]}..{paper.FIG6_RANGE[1]}")
        holds &= len(modes) >= 3
    tension = traced(ctx, "fig06", (0.3, "extension"))
    covered = [e["td"] for e in tension["envelope"]]
    rows.append(f"V̄=0.3: extension m = {sorted({e['m'] for e in tension['envelope']})} from t^d = {min(covered):.2f} "
                f"to {max(covered):.2f}; modes 2..11 first at the checks: {tension['beyond_first'] or 'never'}")
    holds &= ({e["m"] for e in tension["envelope"]} == {1} and not tension["beyond_first"]
              and min(covered) <= paper.FIG6_RANGE[0] and max(covered) >= paper.FIG6_RANGE[1])
    return Outcome("; ".join(rows), holds)
