"""Sec. 4.2.1, Figs. 3-4: the marginal stability of elastic monolayers (no voltage): the snap-through of
inflation, the strain-stiffening near the Gent lock, and the buckling mode selected by the thickness."""

from __future__ import annotations

import numpy as np

from reproduction import paper, pipeline
from reproduction.paper.claims.common import Outcome, claim, first_bifurcation, mode_root, traced
from reproduction.physics import modes, radial


def _switch(curves: dict, from_m: int, to_m: int) -> dict:
    return next(s for s in curves["switches"] if (s["from"], s["to"]) == (from_m, to_m))


@claim("fig3-snap-order", "Fig. 3",
       "the critical internal pressure for triggering the snap-through of a thin balloon is smaller than "
       "that of a thick balloon", "P_snap(0.9) < P_snap(0.6) < P_snap(0.4)", "ordering")
def _snap_order(ctx):
    peaks = {te: pipeline.limit_points_answer(paper.elastic_monolayer(te), snap=False)["limit_points"][0]
             for te in paper.FIG3_WALLS}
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
        points = pipeline.limit_points_answer(scene, snap=False)["limit_points"]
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
    c = {te: first_bifurcation(ctx, paper.elastic_monolayer(te), "compression") for te in paper.FIG3_WALLS}
    text = ", ".join(f"t^e={te}: P̄_c={o['P']:.4f} (m={o['m']})" for te, o in c.items())
    return Outcome(text, c[0.4]["P"] < c[0.6]["P"] < c[0.9]["P"] < 0.0)


@claim("fig3-inner-wrinkles", "Fig. 3 / Sec. 4.2.1", "the outer contour of a buckled thick-walled balloon maintains "
       "the spherical configuration and wrinkles appear on the inner face, while for a thin-walled balloon buckling "
       "affects the whole body", "|U_r(r_o)|/|U_r(r_i)| ≪ 1 (t^e = 0.4), ~1 (t^e = 0.6, 0.9)", "< 0.01 and > 0.5")
def _fig3_shapes(ctx):
    ratios = {}
    for te in paper.FIG3_WALLS:
        scene = paper.elastic_monolayer(te)
        c = first_bifurcation(ctx, scene, "compression")
        ratios[te] = (c["m"], modes.mode_at(scene, "compression", c).surface_ratio())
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
    fig4 = traced(ctx, "fig04", "paper")
    first = fig4["switches"][0]
    edge = first["te"]
    plateau = [e["lambda_i"] for e in fig4["envelope"] if e["te"] <= edge]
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
    found = [first_bifurcation(ctx, paper.elastic_monolayer(te, asks=("stability",)), "compression",
                            "critical_in_modes")["m"] for te in samples]
    upper = _switch(traced(ctx, "fig04", "paper"), 2, 3)["te"]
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
    roots = [mode_root(ctx, paper.elastic_monolayer(te, asks=("stability",)), "compression", 1)["lambda_i"]
             for te in samples]
    found = [(te, r) for te, r in zip(samples, roots) if r is not None]
    fig4 = traced(ctx, "fig04", "paper")
    m1 = [c for c in fig4["curves"] if c["m"] == 1] + [c for c in fig4["checks"] if 1 in c["new_roots"]]
    return Outcome(f"m = 1 roots at t^e = {list(samples)}: {found or 'none'}; traced over t^e = "
                   f"{fig4['range'][0]}...{fig4['range'][1]}: {len(m1)} m = 1 curves", not found and not m1)
