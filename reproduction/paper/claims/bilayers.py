"""Sec. 4.2.3, Figs. 7-8: dielectric-elastic bilayers: the voltage-controlled snap-through (Fig. 7), the necking
the coating suppresses and the critical coating thickness (the phase diagram, in both electrical readings of
the coating), and the pressure-controlled bilayer at V̄ = 0.3 (Fig. 8)."""

from __future__ import annotations

import math

import numpy as np

from reproduction import paper, pipeline
from reproduction.paper.claims.common import Outcome, claim, first_bifurcation, mode_root, traced
from reproduction.physics import thresholds


def _bilayer(te, P, reading="passive-coating"):
    return paper.voltage_controlled_bilayer(te, P, reading)


@claim("fig7-snap-voltage-falls", "Fig. 7",
       "as the pressure increases, the critical voltage required to trigger the snap-through decreases",
       "V_snap(P̄=0.06) < V_snap(P̄=0)", "ordering, for t^e = 1, 0.95, 0.85")
def _snap_voltage_falls(ctx):
    rows, holds = [], True
    for te in paper.FIG7_BALLOONS.values():
        V0, V6 = (pipeline.limit_points_answer(_bilayer(te, P), snap=False)["limit_points"][0]["V"]
                  for P in paper.FIG7_PRESSURES)
        rows.append(f"t^e={te}: {V0:.4f} -> {V6:.4f}")
        holds &= V6 < V0
    return Outcome("; ".join(rows), holds)


@claim("fig7-snap-voltage-rises-with-coating", "Fig. 7",
       "a larger voltage is required to activate the snap-through in balloons with a thick elastic layer",
       "V_snap(0.85) > V_snap(0.95) > V_snap(1)", "ordering at P̄ = 0, μ^e/μ^d = 10")
def _snap_voltage_coating(ctx):
    V = {te: pipeline.limit_points_answer(_bilayer(te, 0.0), snap=False)["limit_points"][0]["V"]
         for te in paper.FIG7_BALLOONS.values()}
    return Outcome(", ".join(f"t^e={te}: V̄={v:.4f}" for te, v in V.items()), V[0.85] > V[0.95] > V[1.0])


@claim("fig7-snap-always", "Fig. 7 / Sec. 4.2.3", "the snap-through instability always exists in bi-layered balloons, "
       "which is independent of the thickness of the elastic layer", "a voltage maximum for every t^e",
       "a maximum of V̄(λ_i) for t^e = 0.85, 0.86, ... 1 and log10(μ^e/μ^d) = -1 ... 1 (Fig. 7's ranges), "
       "P̄ = 0 and 0.06",
       computes="the limit points on a grid of coatings wider than the three balloons drawn")
def _snap_always(ctx):
    tes = np.round(np.arange(0.85, 1.0 + 1e-9, 0.01), 4)
    missing, count, V_range = [], 0, [math.inf, -math.inf]
    for P in paper.FIG7_PRESSURES:
        for log_mu in paper.FIG7_LOG_MU:
            for te in tes:
                scene = paper.voltage_controlled_bilayer(float(te), P, "passive-coating", 10.0 ** log_mu)
                answer = ctx.memo("limit-points", scene.part("geometry", "material", "loading"),
                                  lambda s=scene: pipeline.limit_points_answer(s, snap=False))
                peaks = [p for p in answer["limit_points"] if p["kind"] == "maximum"]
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
    return mode_root(ctx, scene, "extension", 1), pipeline.limit_points_answer(scene, snap=False)["limit_points"][0]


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
                   "the statement holds in the passive-coating reading (fig7-necking-suppressed[passive-coating])",
                   near)


def _critical_te(ctx, mu_ratio, P, reading="passive-coating"):
    """t^e_c at mu^e/mu^d and P̄: a point of Fig. 7's traced curve (passive coating), else the pipeline's turn."""
    if reading == "passive-coating":
        points = traced(ctx, "fig07", P)["turn"]["points"]
        match = [p["te"] for p in points if math.isclose(p["mu_ratio"], mu_ratio, rel_tol=1e-9)]
        if match:
            return match[0]
    return pipeline.critical_coating_answer(paper.BILAYER_TD, mu_ratio, P, reading, ctx.store)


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
    return {te: first_bifurcation(ctx, paper.pressure_controlled_bilayer(te, reading), "compression")
            for te in paper.FIG8_TE}


for _reading in paper.READINGS:
    def _fig8(ctx, _r=_reading):
        c = _fig8_modes(ctx, _r)
        text = ", ".join(f"t^e={te}: m={p['m']} at λ_i={p['lambda_i']:.4f}, P̄={p['P']:.4f}" for te, p in c.items())
        return Outcome(text, c[0.95]["m"] == 5 and c[1.0]["m"] == 5 and c[0.9]["m"] % 2 == 0)

    claim(f"fig8-modes[{_reading}]", "Fig. 8 / Sec. 5", "at V̄ = 0.3, t^d = 0.9, μ^e/μ^d = 10 the critical "
          f"compression mode is m = 5 for t^e = 0.95 and 1, an even mode for t^e = 0.9 ({_reading} reading)",
          "m = 5, 5, even", "exact modes, searched over 1..60")(_fig8)


@claim("fig8-coating-lowers-buckling-risk", "Fig. 8 / Sec. 4.2.3", "the presence of the elastic layer decreases the "
       "risk of buckling (a larger compression is needed)", "P_c(0.9) < P_c(0.95) < P_c(1) < 0",
       "ordering, both readings", slow=True)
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
        found = {te: first_bifurcation(ctx, paper.pressure_controlled_bilayer(te, reading), "extension")
                 for te in paper.FIG8_TE}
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
            snap = pipeline.limit_points_answer(scene, snap=False)["limit_points"][0]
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
          finding="necking (m = 1) is suppressed in the passive-coating reading, but the wrinkling mode m = 11 "
                  "bifurcates before the voltage maximum in both readings, at P̄ = 0 and 0.06, t^e = 0.95 and 0.85")(
        lambda ctx, _r=_reading: _survives(ctx, _r))
