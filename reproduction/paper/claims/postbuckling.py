"""Sec. 5.3, Figs. 9-13: post-buckling by finite elements (imperfection δA = ±1e-5), on the context's mesh: the
kind of each bifurcation in compression (Fig. 9), the buckled shapes (Figs. 10-11) and necking in extension
(Figs. 12-13)."""

from __future__ import annotations

import numpy as np

from reproduction import paper, pipeline
from reproduction.paper.claims.common import Outcome, claim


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
       "branches equal to 5e-4 in P̄ for 0.01 <= A <= 0.1; a limit point on each; departure within 1%",
       slow=True, finite_elements=True)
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
            koiter = [run for scene in paper.koiter_scenes(ctx.mesh)
                      for run in ctx.branches(scene, "compression").values()]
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
    return Outcome(f"+δA: outer surface furthest from the centre at Θ = {bulge:.1f}° (A = {at['A']:.2f}); "
                   f"-δA: inner poles {end.data['pole_gap']:.3f} R_o apart at A = {end.data['A']:.2f}, "
                   f"P̄ = {end.p:.3f} ({ctx.mesh} mesh)",
                   abs(bulge - 90.0) < 3.0 and end.data["pole_gap"] < gap_min)


@claim("fig11-dimple-near-a-pole", "Fig. 11 / Sec. 5.3", "if t^e = 0.95, 1 the bifurcation diagram is symmetric, "
       "and we observe the formation of a dimple close to one of the poles", "a dimple near one pole",
       "the outer surface's deepest point within 35° of a pole at the branch point nearest A = 0.28",
       slow=True, finite_elements=True)
def _dimple(ctx):
    rows, holds = [], True
    for te in (0.95, 1.0):
        runs, _ = _compression_runs(ctx, te)
        plus = runs[paper.DELTA_A]
        A = plus.result.branch.column("A")
        k = _fem_analysis().nearest_point(plus.result, 0.28)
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
