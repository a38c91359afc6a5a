"""The paper's published numbers and statements, each as a computation that checks it.

Every claim names its figure or section, quotes the statement, gives the paper's value, and computes the
reproduced value with a tolerance.  `status` is "reproduced" when the statement holds within the tolerance, or
"differs" when it does not, in which case `reason` documents why (a typo, an ambiguous reading, a convention);
a claim whose difference is documented says so in `expected` so that the test suite asserts what is computed
rather than skipping it.  The same registry feeds `tests/test_claims.py` and the archive's REPRODUCTION.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial
from typing import Callable

from scipy.optimize import brentq

from reproduction import radial
from reproduction.scene import Geometry, Material


@dataclass(frozen=True)
class Outcome:
    reproduced: str      # the computed value(s), as printed in the table
    holds: bool          # does the paper's statement hold within the tolerance?
    detail: str = ""     # what was computed, for the reader of REPRODUCTION.md


@dataclass(frozen=True)
class Claim:
    key: str
    figure: str
    statement: str
    paper_value: str
    tolerance: str
    compute: Callable[[], Outcome]
    expected: str = "reproduced"  # or "differs", with `reason`
    reason: str = ""
    slow: bool = False

    def evaluate(self) -> dict:
        outcome = self.compute()
        status = "reproduced" if outcome.holds else "differs"
        return {"key": self.key, "figure": self.figure, "statement": self.statement,
                "paper_value": self.paper_value, "reproduced_value": outcome.reproduced,
                "tolerance": self.tolerance, "status": status,
                "reason": self.reason if status == "differs" else outcome.detail}


CLAIMS: list[Claim] = []


def claim(key, figure, statement, paper_value, tolerance, expected="reproduced", reason="", slow=False):
    def register(compute):
        CLAIMS.append(Claim(key, figure, statement, paper_value, tolerance, compute, expected, reason, slow))
        return compute
    return register


GENT = Material()


# --- Section 4.2.1, Fig. 3: elastic monolayers -------------------------------------------------------
@claim("fig3-snap-order", "Fig. 3",
       "the critical internal pressure for triggering the snap-through of a thin balloon is smaller than "
       "that of a thick balloon", "P_snap(0.9) < P_snap(0.7) < P_snap(0.5)", "ordering")
def _snap_order():
    peaks = {te: radial.pressure_limit_points(0.0, Geometry(1.0, te), GENT)[0] for te in (0.9, 0.7, 0.5)}
    text = ", ".join(f"t^e={te}: P̄={p.P:.4f} at λ_i={p.lambda_i:.4f}" for te, p in peaks.items())
    return Outcome(text, peaks[0.9].P < peaks[0.7].P < peaks[0.5].P)


# --- Section 4.2.2, Figs. 5-6: DE monolayers ---------------------------------------------------------
def voltage_induced_stretch(td: float, V: float) -> float:
    """lambda_i^V: inner stretch of the DE monolayer under V̄ alone (P̄ = 0), the smallest equilibrium."""
    return float(radial.equilibria(0.0, V, Geometry(td, 1.0), GENT)[0])


@claim("fig6-lambda-V", "Fig. 6 / Sec. 4.2.2",
       "for V̄ = 0.1 the balloon expands radially to λ_i^V = 1.014", "1.014", "±0.001 (three digits)")
def _lambda_V():
    at = {td: voltage_induced_stretch(td, 0.1) for td in (0.3, 0.5, 0.9)}
    where = brentq(lambda td: voltage_induced_stretch(td, 0.1) - 1.014, 0.2, 0.6, xtol=1e-6)
    text = (", ".join(f"t^d={td}: {v:.4f}" for td, v in at.items()) + f"; 1.014 is reached at t^d = {where:.3f}")
    detail = ("λ_i^V depends on t^d (it falls from 1.0143 at t^d = 0.3 to 1.0020 at t^d = 0.9); the paper's "
              "value holds at t^d = 0.30, the thick end of Fig. 6's range, not at the t^d = 0.9 of Fig. 5")
    return Outcome(text, abs(at[0.3] - 1.014) <= 1e-3, detail)


# --- Section 4.2.3, Fig. 7: bilayers under voltage ---------------------------------------------------
@claim("fig7-snap-voltage-falls", "Fig. 7",
       "as the pressure increases, the critical voltage required to trigger the snap-through decreases",
       "V_snap(P̄=0.06) < V_snap(P̄=0)", "ordering, for t^e = 1, 0.95, 0.85")
def _snap_voltage_falls():
    rows, holds = [], True
    for te in (1.0, 0.95, 0.85):
        g = Geometry(0.9, te)
        mat = Material(mu_ratio=10.0)
        V0 = radial.voltage_limit_points(0.0, g, mat)[0].V
        V6 = radial.voltage_limit_points(0.06, g, mat)[0].V
        rows.append(f"t^e={te}: {V0:.4f} -> {V6:.4f}")
        holds &= V6 < V0
    return Outcome("; ".join(rows), holds)


@claim("fig7-snap-voltage-rises-with-coating", "Fig. 7",
       "a larger voltage is required to activate the snap-through in balloons with a thick elastic layer",
       "V_snap(0.85) > V_snap(0.95) > V_snap(1)", "ordering at P̄ = 0, μ^e/μ^d = 10")
def _snap_voltage_coating():
    V = {te: radial.voltage_limit_points(0.0, Geometry(0.9, te), Material(mu_ratio=10.0))[0].V
         for te in (1.0, 0.95, 0.85)}
    return Outcome(", ".join(f"t^e={te}: V̄={v:.4f}" for te, v in V.items()), V[0.85] > V[0.95] > V[1.0])


# --- Section 4.2 / 4.3, Figs. 3-8: the statements of issue 4 ----------------------------------------------
# Paths, thresholds and the two electrical readings are those of reproduction.stability and docs/incremental.md;
# modes 1..11 are the paper's search, "1..60" adds reproduction.thresholds.MORE_MODES.
READINGS = ("grounded-interface", "passive-coating")


def _elastic_path(te):
    from reproduction import stability
    return stability.loading_path(Geometry(1.0, te), GENT, "P", 0.0, "compression")


@lru_cache(maxsize=None)
def _elastic_threshold(te):
    """(path, first bifurcation over modes 1..60) of the elastic monolayer in compression (the Fig. 3 claims)."""
    from reproduction import thresholds
    path = _elastic_path(te)
    return path, thresholds.thresholds([path])[2][0]


@claim("fig4-plateau", "Fig. 4 / Sec. 4.2.1",
       "for thick balloons with t^e <= 0.45 buckling occurs once λ_i reaches λ_i^c = 0.684, independently of the "
       "thickness (modes 1..11 as the paper; no mode up to 60 comes first)", "0.684 for t^e <= 0.45",
       "±0.001 (three digits); spread over t^e < 1e-4; boundary of the plateau 0.45 ± 0.01", slow=True)
def _fig4_plateau():
    from reproduction import stability, thresholds
    tes = (0.3, 0.35, 0.4, 0.44)
    paths = [_elastic_path(te) for te in tes]
    _, paper, overall = thresholds.thresholds(paths)
    lam = [c.lambda_i for c in paper]
    # the plateau ends where the m = 2 threshold rises above it
    edge = brentq(lambda te: float(stability.first_roots([_elastic_path(te)], 2)[0]) - lam[0], 0.4, 0.5, xtol=1e-5)
    text = (", ".join(f"t^e={te}: {l:.5f} (m={c.m})" for te, l, c in zip(tes, lam, paper))
            + f"; same over m <= 60: {all(o.m == c.m for o, c in zip(overall, paper))}; m = 2 takes over at "
            f"t^e = {edge:.4f}")
    holds = (all(abs(l - 0.684) <= 1e-3 for l in lam) and max(lam) - min(lam) < 1e-4
             and all(o.m == c.m for o, c in zip(overall, paper)) and abs(edge - 0.45) <= 0.01)
    return Outcome(text, holds, "the plateau is modes 9-10 (λ_i^c = 0.68422); at t^e = 0.45 itself m = 2 is already "
                   f"critical (the plateau ends at t^e = {edge:.3f}, the paper's 0.45 to its two digits)")


@claim("fig4-mode2-window", "Fig. 4 / Sec. 4.2.1", "the buckling mode m = 2 occurs in moderately thick balloons "
       "(0.45 < t^e < 0.7)", "m = 2 for 0.45 < t^e < 0.7", "m = 2 at t^e = 0.46, 0.55, 0.65, 0.69; window ends 0.7 ± 0.02")
def _fig4_window():
    from reproduction import stability
    samples = (0.46, 0.55, 0.65, 0.69)
    _, critical = stability.marginal_sweep([_elastic_path(te) for te in samples], range(1, 12))
    found = [int(k) + 1 for k in critical]

    def m2_minus_m3(te):
        path = [_elastic_path(te)]
        return float(stability.first_roots(path, 2)[0] - stability.first_roots(path, 3)[0])
    upper = brentq(m2_minus_m3, 0.69, 0.74, xtol=1e-5)
    return Outcome(f"critical m = {found} at t^e = {list(samples)}; m = 3 takes over at t^e = {upper:.4f}",
                   found == [2, 2, 2, 2] and abs(upper - 0.7) <= 0.02)


@claim("fig4-higher-modes", "Fig. 4 / Sec. 4.2.1", "for thick (t^e <= 0.45) and thin (t^e >= 0.75) balloons higher "
       "modes (m > 2) are selected, strongly depending on the aspect ratio", "m > 2", "critical m > 2 at every sample",
       slow=True)
def _fig4_higher():
    from reproduction import thresholds
    samples = (0.3, 0.45, 0.75, 0.8, 0.85, 0.9, 0.95, 0.99)
    _, paper, overall = thresholds.thresholds([_elastic_path(te) for te in samples])
    text = ", ".join(f"t^e={te}: m={p.m}" + (f" (m={o.m} over 1..60)" if o.m != p.m else "")
                     for te, p, o in zip(samples, paper, overall))
    holds = all(p.m > 2 for te, p in zip(samples, paper) if te != 0.45) and paper[1].m == 2
    return Outcome(text, holds, "t^e = 0.45 is the edge of the plateau: m = 2 there (see fig4-plateau); "
                   "above t^e = 0.98 a mode beyond the paper's 11 comes first")


@claim("fig4-m1-never", "Fig. 4 / Sec. 4.2.1", "the buckling mode m = 1 is not allowed independently of the "
       "thickness of the balloon", "no m = 1 bifurcation", "no root of the deflated m = 1 function on any path")
def _fig4_m1():
    import numpy as np
    from reproduction import stability
    samples = (0.3, 0.45, 0.6, 0.75, 0.9, 0.99)
    roots = stability.first_roots([_elastic_path(te) for te in samples], 1)
    return Outcome(f"m = 1 roots at t^e = {list(samples)}: {roots.tolist()}", bool(np.all(np.isnan(roots))))


@claim("fig3-thin-buckles-first", "Fig. 3 / Sec. 4.2.1", "compared with a thick-walled balloon, a balloon with a "
       "smaller thickness is more susceptible to buckling; a critical compression (P̄ < 0) is required",
       "P_c(0.4) < P_c(0.6) < P_c(0.9) < 0", "ordering")
def _fig3_susceptible():
    tes = (0.4, 0.6, 0.9)
    overall = [_elastic_threshold(te)[1] for te in tes]
    text = ", ".join(f"t^e={te}: P̄_c={o.P:.4f} (m={o.m})" for te, o in zip(tes, overall))
    return Outcome(text, overall[0].P < overall[1].P < overall[2].P < 0.0)


@claim("fig3-inner-wrinkles", "Fig. 3 / Sec. 4.2.1", "the outer contour of a buckled thick-walled balloon maintains "
       "the spherical configuration and wrinkles appear on the inner face, while for a thin-walled balloon buckling "
       "affects the whole body", "|U_r(r_o)|/|U_r(r_i)| ≪ 1 (t^e = 0.4), ~1 (t^e = 0.9)", "< 0.01 and > 0.5")
def _fig3_shapes():
    from reproduction import thresholds
    ratios = {}
    for te in (0.4, 0.6, 0.9):
        path, c = _elastic_threshold(te)
        ratios[te] = (c.m, thresholds.mode_shape(path, c.lambda_i, c.m).surface_ratio())
    text = ", ".join(f"t^e={te}: m={m}, ratio {r:.4f}" for te, (m, r) in ratios.items())
    return Outcome(text, ratios[0.4][1] < 0.01 and ratios[0.6][1] > 0.5 and ratios[0.9][1] > 0.5)


def _de_paths(td, V, te=1.0, mu_ratio=1.0):
    from reproduction import stability
    g, mat = Geometry(td, te), Material(mu_ratio=mu_ratio)
    return (stability.loading_path(g, mat, "P", V, "compression"), stability.loading_path(g, mat, "P", V, "extension"))


def _snap_window(td, V, te=1.0, mu_ratio=1.0):
    """(λ_i at the pressure maximum, λ_i of the stiffened state it jumps to at the same pressure)."""
    snap, target = radial.snap_through(V, Geometry(td, te), Material(mu_ratio=mu_ratio))
    return snap.lambda_i, target


def _low_voltage_snap(tds, more_modes):
    """Compression threshold and the first bifurcation up to the snap target at V̄ = 0.1 (modes 1..11 or 1..60)."""
    from reproduction import stability, thresholds
    rows, holds = [], True
    for td in tds:
        comp, ext = _de_paths(td, 0.1)
        snap, target = _snap_window(td, 0.1)
        upto = stability.LoadingPath(ext.geometry, ext.material, "P", 0.1, ext.start, target)
        more = thresholds.MORE_MODES if more_modes else ()
        c = thresholds.thresholds([comp], more_modes=more)[2][0]
        e = thresholds.thresholds([upto], more_modes=more)[2][0]
        rows.append(f"t^d={td}: × m={c.m} at P̄={c.P:.4f}; snap {snap:.3f} -> {target:.3f}: "
                    + ("no bifurcation" if e is None else f"m={e.m} at λ_i={e.lambda_i:.4f}"))
        holds &= c.P < 0.0 and e is None
    return Outcome("; ".join(rows), holds)


@claim("fig5-low-voltage", "Fig. 5 / Sec. 4.2.2", "at V̄ = 0.1 the DE balloon (t^d = 0.9) buckles only under a "
       "critical compression (P̄ < 0) and survives the snap-through without encountering buckling",
       "no bifurcation from λ_i^V to the snap target", "modes 1..60; t^d = 0.7, 0.9, 0.98", slow=True)
def _fig5_low():
    return _low_voltage_snap((0.7, 0.9, 0.98), more_modes=True)


@claim("fig6-low-voltage-snap[m<=11]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, across Fig. 6's t^d (modes 1..11, the paper's search)", "no bifurcation",
       "t^d = 0.3, 0.5, 0.7, 0.9, 0.98", slow=True)
def _fig6_low_paper():
    return _low_voltage_snap((0.3, 0.5, 0.7, 0.9, 0.98), more_modes=False)


@claim("fig6-low-voltage-snap[m<=60]", "Fig. 6 / Sec. 4.2.2", "at V̄ = 0.1 no bifurcation occurs during the "
       "snap-through process, for the thick walls of Fig. 6 (modes up to 60)", "no bifurcation", "t^d = 0.3, 0.5",
       slow=True)
def _fig6_low_all():
    outcome = _low_voltage_snap((0.3, 0.5), more_modes=True)
    return Outcome(outcome.reproduced, outcome.holds,
                   "an earlier step count (per M |Δ ln r| only) reported m = 40-60 roots here (t^d = 0.3: λ_i = 4.885); "
                   "they were under-resolution artefacts: with the step count scaled by the stiffness of the inflated "
                   "wall the function at 16, 32, 64 steps per decay agrees to 1e-6 and keeps its sign, and the "
                   "shooting determinant's sign is not reliable there (at m = 60 it flips with rtol at constant "
                   "magnitude)")


@claim("fig5-necking", "Figs. 5-6 / Sec. 4.2.2", "at V̄ = 0.3 a bifurcation in extension emerges along the path of "
       "the snap-through, after the snap-through; its critical mode is always m = 1 (necking)",
       "m = 1, λ_snap < λ_neck < snap target", "modes 1..60 at t^d = 0.9; modes 1..11 at t^d = 0.3 ... 0.98", slow=True)
def _fig5_necking():
    from reproduction import thresholds
    rows, holds = [], True
    for td in (0.3, 0.5, 0.7, 0.9, 0.98):
        _, ext = _de_paths(td, 0.3)
        snap, target = _snap_window(td, 0.3)
        e = thresholds.thresholds([ext], more_modes=thresholds.MORE_MODES if td == 0.9 else ())[2][0]
        rows.append(f"t^d={td}: m={e.m} at λ_i={e.lambda_i:.4f} (snap {snap:.4f}, target {target:.3f})")
        holds &= e.m == 1 and snap < e.lambda_i < target
    return Outcome("; ".join(rows), holds)


def _voltage_path(te, P, mu_ratio=10.0):
    """The V̄-controlled path of t^d = 0.9 at fixed P̄ and its voltage maximum (the snap-through)."""
    from reproduction import stability
    g, mat = Geometry(0.9, te), Material(mu_ratio=mu_ratio)
    return stability.loading_path(g, mat, "V", P, "extension"), radial.voltage_limit_points(P, g, mat)[0]


def _necking_on_voltage_path(te, P, reading, mu_ratio=10.0):
    from reproduction import stability
    path, snap = _voltage_path(te, P, mu_ratio)
    return stability.critical_points(path, [1], electrical=reading)[0], snap


@claim("fig7-necking-te1-at-snap", "Fig. 7 / Sec. 4.2.3", "for t^e = 1 (balloon A) necking occurs with the "
       "snap-through, the thresholds of the two instabilities being very close", "m = 1 root next to the snap-through",
       "|λ_neck - λ_snap| < 0.1 at P̄ = 0.06, < 1e-3 at P̄ = 0")
def _fig7_te1():
    rows, holds = [], True
    for P, tol in ((0.0, 1e-3), (0.06, 0.1)):
        neck, snap = _necking_on_voltage_path(1.0, P, "grounded-interface")
        rows.append(f"P̄={P}: necking λ_i={neck.lambda_i:.5f} (V̄={neck.V:.6f}), snap λ_i={snap.lambda_i:.5f} "
                    f"(V̄={snap.V:.6f})")
        holds &= neck.found and abs(neck.lambda_i - snap.lambda_i) < tol
    return Outcome("; ".join(rows), holds, "no coating: both electrical readings coincide")


@claim("fig7-necking-te1-after-snap", "Fig. 7 / Sec. 4.2.3", "for t^e = 1 a bifurcation in tension (necking) occurs "
       "after the snap-through instability is triggered, at P̄ = 0 and 0.06", "λ_neck > λ_snap", "strict ordering",
       expected="differs",
       reason="at P̄ = 0.06 necking follows the snap-through (λ_i 1.4276 > 1.3512), but at P̄ = 0 the m = 1 root "
              "(λ_i = 1.30051, V̄ = 0.6888212) precedes the voltage maximum (λ_i = 1.30070, V̄ = 0.6888212) by "
              "1.9e-4 in λ_i and 5e-8 in V̄, confirmed by determinant shooting: the two coincide to plotting "
              "accuracy, the paper's 'very close' (claim fig7-necking-te1-at-snap)")
def _fig7_te1_order():
    rows, holds = [], True
    for P in (0.0, 0.06):
        neck, snap = _necking_on_voltage_path(1.0, P, "grounded-interface")
        rows.append(f"P̄={P}: λ_neck - λ_snap = {neck.lambda_i - snap.lambda_i:+.2e}")
        holds &= neck.lambda_i > snap.lambda_i
    return Outcome("; ".join(rows), holds)


def _suppressed(reading):
    rows, holds = [], True
    for P in (0.0, 0.06):
        for te in (0.95, 0.85):
            neck, snap = _necking_on_voltage_path(te, P, reading)
            rows.append(f"P̄={P}, t^e={te}: " + (f"m = 1 at λ_i={neck.lambda_i:.4f} (snap {snap.lambda_i:.4f})"
                                                  if neck.found else "no m = 1 root"))
            holds &= not neck.found
    return Outcome("; ".join(rows), holds)


for _reading, _expected, _reason in (
        ("passive-coating", "reproduced", ""),
        ("grounded-interface", "differs",
         "with the interface electrode grounded in the increment, an m = 1 root sits next to the voltage maximum for "
         "every coating (before it at P̄ = 0, just after it for t^e = 0.95 at P̄ = 0.06), and higher modes bifurcate "
         "still earlier (t^e = 0.85: m = 20 at λ_i = 1.04): the coating suppresses nothing; the statement holds in "
         "the passive-coating reading")):
    claim(f"fig7-necking-suppressed[{_reading}]", "Fig. 7 / Sec. 4.2.3",
          "covering the DE balloon with an elastic layer (t^e = 0.95, 0.85, μ^e/μ^d = 10) suppresses the bifurcation "
          f"in tension at P̄ = 0 and 0.06 ({_reading} reading)", "no necking", "no m = 1 root on the V̄-path",
          expected=_expected, reason=_reason)(lambda _r=_reading: _suppressed(_r))


def _critical_te(reading, mu_ratio, P, xtol=1e-6):
    from reproduction import thresholds
    return thresholds.critical_coating(0.9, mu_ratio, P, reading, xtol=xtol)


@claim("fig7-critical-te[passive-coating]", "Fig. 7 / Sec. 4.2.3", "for μ^e = μ^d at P̄ = 0 the necking is suppressed "
       "for t^e < 0.976 (passive-coating reading)", "0.976", "±0.001 (read off the phase diagram)")
def _fig7_te_c_passive():
    te_c = _critical_te("passive-coating", 1.0, 0.0)
    return Outcome(f"t^e_c = {te_c:.5f}", abs(te_c - 0.976) <= 1e-3)


@claim("fig7-critical-te[grounded-interface]", "Fig. 7 / Sec. 4.2.3", "for μ^e = μ^d at P̄ = 0 the necking is "
       "suppressed for t^e < 0.976 (grounded-interface reading)", "0.976", "±0.001", expected="differs",
       reason="in this reading the m = 1 function has roots next to both voltage limit points for every t^e in "
              "[0.9, 1): its largest value along the path stays positive, there is no critical t^e")
def _fig7_te_c_grounded():
    import numpy as np
    from reproduction import thresholds
    margins = {te: thresholds.necking_margin(te, 0.9, 1.0, 0.0, "grounded-interface") for te in (0.9, 0.95, 0.97, 0.99)}
    te_c = _critical_te("grounded-interface", 1.0, 0.0, xtol=1e-4)
    text = ", ".join(f"t^e={te}: margin {m:+.2e}" for te, m in margins.items()) + f"; t^e_c = {te_c}"
    return Outcome(text, bool(np.isfinite(te_c) and abs(te_c - 0.976) <= 1e-3))


@claim("fig7-critical-thickness-pressure", "Fig. 7 / Sec. 4.2.3", "as the internal pressure increases, the critical "
       "thickness of the elastic layer required to suppress necking decreases (passive-coating reading)",
       "1 - t^e_c(P̄ = 0.06) < 1 - t^e_c(P̄ = 0)", "ordering at μ^e/μ^d = 1 and 10", slow=True)
def _fig7_pressure():
    te = {(mu, P): _critical_te("passive-coating", mu, P, xtol=1e-5) for mu in (1.0, 10.0) for P in (0.0, 0.06)}
    text = ", ".join(f"μ^e/μ^d={mu:g}, P̄={P:g}: t^e_c={v:.5f}" for (mu, P), v in te.items())
    return Outcome(text, te[(1.0, 0.06)] > te[(1.0, 0.0)] and te[(10.0, 0.06)] > te[(10.0, 0.0)],
                   "the critical t^e rises with P̄ (the coating may be thinner); issue 4's paraphrase 'the critical "
                   "t^e falls' inverts the paper's 'critical thickness decreases'")


@claim("fig7-critical-thickness-stiffness", "Fig. 7 / Sec. 4.2.3", "as the stiffness of the elastic layer increases "
       "(μ^e = 10 μ^d), the critical thickness of the elastic layer required to suppress necking decreases",
       "1 - t^e_c(μ^e/μ^d = 10) < 1 - t^e_c(1)", "ordering, beyond the 1e-5 resolution, at P̄ = 0 and 0.06", slow=True,
       expected="differs",
       reason="passive-coating reading (the one that reproduces t^e_c = 0.976): at P̄ = 0 t^e_c is independent of "
              "μ^e/μ^d to 1e-4 (0.97539-0.97541 from μ^e/μ^d = 0.1 to 3; 0.97528 at 10), and at P̄ = 0.06 it falls "
              "from 0.9792 (μ^e = μ^d) to 0.9762 (10): a stiffer coating needs a slightly thicker one.  The "
              "suppression in this reading comes from the coating's electrical condition (a grounded dielectric over "
              "the outer electrode), not from its stiffness; the grounded-interface reading has no critical t^e at "
              "all.  Issue 4's paraphrase (critical t^e falls with μ^e/μ^d) holds at P̄ = 0.06 only")
def _fig7_stiffness():
    te = {(mu, P): _critical_te("passive-coating", mu, P, xtol=1e-5) for mu in (1.0, 10.0) for P in (0.0, 0.06)}
    text = ", ".join(f"μ^e/μ^d={mu:g}, P̄={P:g}: t^e_c={v:.5f}" for (mu, P), v in te.items())
    return Outcome(text, te[(10.0, 0.0)] > te[(1.0, 0.0)] + 1e-5 and te[(10.0, 0.06)] > te[(1.0, 0.06)] + 1e-5)


@lru_cache(maxsize=None)
def _fig8_modes(reading):
    from reproduction import thresholds
    out = {}
    for te in (0.9, 0.95, 1.0):
        comp, _ = _de_paths(0.9, 0.3, te, 10.0)
        out[te] = thresholds.thresholds([comp], reading)[2][0]
    return out


for _reading in READINGS:
    def _fig8(_r=_reading):
        c = _fig8_modes(_r)
        text = ", ".join(f"t^e={te}: m={p.m} at λ_i={p.lambda_i:.4f}, P̄={p.P:.4f}" for te, p in c.items())
        return Outcome(text, c[0.95].m == 5 and c[1.0].m == 5 and c[0.9].m % 2 == 0)

    claim(f"fig8-modes[{_reading}]", "Fig. 8 / Sec. 5", "at V̄ = 0.3, t^d = 0.9, μ^e/μ^d = 10 the critical "
          f"compression mode is m = 5 for t^e = 0.95 and 1, an even mode for t^e = 0.9 ({_reading} reading)",
          "m = 5, 5, even", "exact modes, searched over 1..60")(_fig8)


@claim("fig8-coating-lowers-buckling-risk", "Fig. 8 / Sec. 4.2.3", "the presence of the elastic layer decreases the "
       "risk of buckling (a larger compression is needed)", "P_c(0.9) < P_c(0.95) < P_c(1) < 0", "ordering, both readings",
       slow=True)
def _fig8_risk():
    rows, holds = [], True
    for reading in READINGS:
        c = _fig8_modes(reading)
        rows.append(f"{reading}: " + ", ".join(f"{te}: {p.P:.4f}" for te, p in c.items()))
        holds &= c[0.9].P < c[0.95].P < c[1.0].P < 0.0
    return Outcome("; ".join(rows), holds)


@claim("fig8-necking-suppressed", "Fig. 8 / Sec. 4.2.3", "under pressure control at V̄ = 0.3 (t^d = 0.9, "
       "μ^e/μ^d = 10) the monolayer (t^e = 1) necks and the elastic layer (t^e = 0.95, 0.9) suppresses the necking",
       "■ only for t^e = 1", "first bifurcation in extension over modes 1..60, both readings", slow=True)
def _fig8_necking():
    from reproduction import thresholds
    rows, holds = [], True
    for reading in READINGS:
        found = {}
        for te in (0.9, 0.95, 1.0):
            _, ext = _de_paths(0.9, 0.3, te, 10.0)
            found[te] = thresholds.thresholds([ext], reading)[2][0]
        rows.append(f"{reading}: " + ", ".join(f"t^e={te}: " + ("none" if e is None else f"m={e.m} at {e.lambda_i:.4f}")
                                               for te, e in found.items()))
        holds &= found[0.9] is None and found[0.95] is None and found[1.0] is not None and found[1.0].m == 1
    return Outcome("; ".join(rows), holds)


def _survives(reading):
    from reproduction import stability
    rows, holds = [], True
    for P in (0.0, 0.06):
        for te in (0.95, 0.85):
            path, snap = _voltage_path(te, P)
            first = stability.marginal(stability.critical_points(path, range(1, 12), electrical=reading), path)
            rows.append(f"P̄={P}, t^e={te}: " + ("none" if first is None else
                        f"m={first.m} at λ_i={first.lambda_i:.4f}, V̄={first.V:.4f}") + f" (snap {snap.lambda_i:.4f})")
            holds &= first is None or first.lambda_i > snap.lambda_i
    return Outcome("; ".join(rows), holds)


for _reading in READINGS:
    claim(f"fig7-survives-snap[{_reading}]", "Fig. 7 / Sec. 4.2.3",
          "with the elastic layer (t^e = 0.95, 0.85, μ^e/μ^d = 10) the structure can survive the snap-through and "
          f"achieve large deformation (no bifurcation of modes 1..11 before the snap-through; {_reading} reading)",
          "no bifurcation before the voltage maximum", "first bifurcation over m = 1..11 along the V̄-path", slow=True,
          expected="differs",
          reason="necking (m = 1) is suppressed in the passive-coating reading, but a wrinkling mode within the paper's "
                 "own search (m = 11, its top; higher modes come earlier still, e.g. m = 20 at λ_i = 1.04 for "
                 "t^e = 0.85) bifurcates before the voltage maximum in both readings, at λ_i = 1.08-1.30 against the "
                 "snap at 1.34-1.38: the DE layer, compressed by its Maxwell stress under the stiff coating at "
                 "V̄ = 1.5-2.1, wrinkles first (docs/reproduction.md, Fig. 7)")(lambda _r=_reading: _survives(_r))


def evaluate(include_slow: bool = True) -> list[dict]:
    return [c.evaluate() for c in CLAIMS if include_slow or not c.slow]


def markdown_table(rows: list[dict]) -> str:
    head = "| figure | statement | paper | reproduced | tolerance | status | reason / detail |\n|---|---|---|---|---|---|---|\n"
    cell = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    return head + "".join(
        "| " + " | ".join(cell(r[k]) for k in ("figure", "statement", "paper_value", "reproduced_value",
                                                "tolerance", "status", "reason")) + " |\n" for r in rows)


# --- Section 5.3, Figs. 9-13: post-buckling by finite elements (delta A = +-1e-5) ---------------------------
# Each statement is a function of the mesh: the registry runs the coarse mesh (make test-slow), the benchmark
# benchmarks/bench_postbuckling.py the paper's.
KOITER_DELTAS = (3e-6, 5e-6, 1e-5, 2e-5, 4e-5)  # -delta A side of t^e = 0.9, where the path turns


@lru_cache(maxsize=None)
def _critical_mode_and_vector(te: float, side: str, mesh: str):
    """The impedance threshold and the FE critical mode of a case, computed once per process (the critical mode
    depends on neither A_max nor delta A)."""
    from reproduction.fem import postbuckling as pb

    case = pb.Case(te=te, side=side, mesh=mesh)
    critical = pb.critical_mode(case)
    return critical, pb.critical_eigenvector(case, critical)


def _postbuckling_branches(te: float, side: str, mesh: str):
    """(critical, vector, plus, minus): the impedance threshold, the FE critical mode and the two imperfect FE
    branches, cut at A = 0.12."""
    from reproduction.fem import postbuckling as pb

    case = pb.Case(te=te, side=side, A_max=0.12, mesh=mesh)
    critical, vector = _critical_mode_and_vector(te, side, mesh)
    runs = [pb.imperfect_run(case, d, critical=critical, mode=vector, quiet=True)[0] for d in (1e-5, -1e-5)]
    return critical, vector, runs[0], runs[1]


def _curves_gap(plus, minus, grid):
    from reproduction.fem.postbuckling import bifurcated
    import numpy as np

    (A_p, P_p), (A_m, P_m) = bifurcated(plus), bifurcated(minus)
    return np.abs(np.interp(grid, A_p, P_p) - np.interp(grid, A_m, P_m))


def odd_pitchfork(mesh: str = "coarse") -> Outcome:
    """t^e = 0.95 and 1: m = 5, P̄(A) the same for both signs of delta A, a limit point (subcritical), the
    departure within 1% of the impedance threshold."""
    import numpy as np
    from reproduction.fem.postbuckling import departure

    rows, holds = [], True
    for te in (0.95, 1.0):
        critical, _, plus, minus = _postbuckling_branches(te, "compression", mesh)
        gap = float(np.max(_curves_gap(plus, minus, np.linspace(0.01, 0.1, 10))))
        folds = all(r.branch.events("fold") for r in (plus, minus))
        off = max(abs(departure(r) / critical["P"] - 1) for r in (plus, minus))
        rows.append(f"t^e={te}: m={critical['m']}, |ΔP̄(A)| <= {gap:.1e}, limit point: {folds}, "
                    f"departure {100 * off:.2f}% from P̄_c={critical['P']:.5f}")
        holds &= critical["m"] == 5 and gap < 5e-4 and folds and off < 1e-2
    return Outcome("; ".join(rows) + f" ({mesh} mesh)", holds)


def even_transcritical(mesh: str = "coarse") -> Outcome:
    """t^e = 0.9: even m, the two branches differ, and the threshold of the model without imperfection (Koiter's
    law fitted to the limit points of the -delta A side, `fem.postbuckling.limit_point_study`) within 1% of the
    impedance threshold.  The departures at the paper's delta A = 1e-5 are reported beside it: at a transcritical
    point the limit point moves like delta A^(1/2), 1.1% at 1e-5 on the paper mesh."""
    import numpy as np
    from reproduction.fem import postbuckling as pb

    critical, vector, plus, minus = _postbuckling_branches(0.9, "compression", mesh)
    gap = float(np.min(_curves_gap(plus, minus, np.linspace(0.02, 0.1, 9))))
    offsets = [pb.departure(r) / critical["P"] - 1 for r in (plus, minus)]
    study = pb.limit_point_study(pb.Case(te=0.9, mesh=mesh), [-d for d in KOITER_DELTAS], "transcritical",
                                 critical, vector)
    fit = study["fit"]
    off = fit.P_c / critical["P"] - 1
    return Outcome(f"m={critical['m']}, min |ΔP̄(A)| = {gap:.3f}; Koiter fit of {len(KOITER_DELTAS)} limit points: "
                   f"P̄_c = {fit.P_c:.5f} ({100 * off:+.2f}% from the impedance {critical['P']:.5f}), "
                   f"intrinsic imperfection {fit.eps:.1e}, fit residual {fit.residual:.0e}; departures at δA = ±1e-5: "
                   f"{100 * offsets[0]:+.2f}% / {100 * offsets[1]:+.2f}% ({mesh} mesh)",
                   critical["m"] % 2 == 0 and gap > 0.01 and abs(off) < 1e-2 and fit.residual < 1e-4)


def even_mode_shapes(mesh: str = "coarse") -> Outcome:
    """t^e = 0.9: the +delta A branch bulges most at the equator, the -delta A branch closes the poles."""
    from reproduction.fem import postbuckling as pb

    case = pb.Case(te=0.9, mesh=mesh)
    shapes = pb.even_mode_shapes(case, *_critical_mode_and_vector(0.9, "compression", mesh))
    return Outcome(f"+δA: outer surface furthest from the centre at Θ = {shapes['bulge_theta_deg']:.1f}° "
                   f"(A = {shapes['A_plus']:.2f}); -δA: inner poles {shapes['pole_gap']:.3f} R_o apart at "
                   f"A = {shapes['A_minus']:.2f}, P̄ = {shapes['P_minus']:.3f} ({mesh} mesh)",
                   abs(shapes["bulge_theta_deg"] - 90.0) < 3.0 and shapes["pole_gap"] < case.pole_gap_min)


def only_monolayer_necks(mesh: str = "coarse") -> Outcome:
    """Extension: t^e = 1 bifurcates in m = 1 after its snap-through fold, within 1% of the impedance threshold,
    the wall thinning monotonically along the branch; t^e = 0.95 stays radially symmetric up to lambda_i = 1.9."""
    import numpy as np
    from reproduction.fem import postbuckling as pb

    critical, _, plus, _ = _postbuckling_branches(1.0, "extension", mesh)
    off = pb.departure(plus) / critical["P"] - 1
    after_fold = plus.branch.events("fold")[0].p > critical["P"]
    A = plus.branch.column("A")
    ratio = (plus.branch.column("thickness_min") / plus.branch.column("thickness_max"))[A > 1e-2]
    thinning = bool(np.all(np.diff(ratio) < 0))
    coated = pb.symmetric_path(pb.Case(te=0.95, side="extension", mesh=mesh, P_range=(0.0, 2.0)), 1.9)
    return Outcome(f"t^e=1: m={critical['m']}, departure {100 * off:+.2f}% from P̄_c={critical['P']:.5f}, after the "
                   f"snap-through fold: {after_fold}, thickness ratio {ratio[0]:.2f} -> {ratio[-1]:.2f} "
                   f"(monotone: {thinning}); t^e=0.95: {coated['bifurcations']} bifurcations, A <= "
                   f"{coated['A_max']:.1e} up to λ̄_i = {coated['lambda_max']:.2f} ({mesh} mesh)",
                   critical["m"] == 1 and abs(off) < 1e-2 and after_fold and thinning and ratio[-1] < 0.85
                   and coated["bifurcations"] == 0 and coated["A_max"] < 1e-3)


# (key, figure, statement, paper value, tolerance, statement as a function of the mesh); registered on the
# coarse mesh, evaluated on the paper's by benchmarks/bench_postbuckling.py
SECTION5 = (
    ("fig9-odd-pitchfork", "Fig. 9 / Sec. 5.3",
     "for t^e = 0.95 and 1 the buckling mode is m = 5, the diagram is symmetric under δA -> -δA and the "
     "bifurcation is a subcritical pitchfork, in good agreement with the theoretical threshold",
     "m = 5, symmetric, subcritical", "branches equal to 5e-4 in P̄ for 0.01 <= A <= 0.1; departure within 1%",
     odd_pitchfork),
    ("fig9-even-transcritical", "Fig. 9 / Sec. 5.3",
     "for t^e = 0.9 the buckling mode is even, not symmetric under δA -> -δA, and the bifurcation is "
     "transcritical, in good agreement with the theoretical threshold", "even m, two different branches",
     "branches differ by > 0.01 in P̄ for 0.02 <= A <= 0.1; zero-imperfection threshold within 1%",
     even_transcritical),
    ("fig10-protrusion-and-pole-contact", "Fig. 10 / Sec. 5.3",
     "for t^e = 0.9 one branch forms a protrusion along the equatorial line, on the other the two poles collapse "
     "until the shell reaches a self-contacting configuration", "equatorial protrusion; poles in contact",
     "largest outer radius within 3° of the equator; inner poles closer than 0.02 R_o (no contact in the model)",
     even_mode_shapes),
    ("fig12-only-monolayer-necks", "Figs. 12-13 / Sec. 5.3",
     "in extension only the DE balloon (t^e = 1) undergoes necking, a bifurcation beyond the snap-through "
     "threshold, with a progressive thinning of the dielectric elastomer", "t^e = 1 necks, t^e = 0.95 does not",
     "departure within 1%; thinning monotone; t^e = 0.95: no bifurcation, A < 1e-3 up to λ̄_i = 1.9",
     only_monolayer_necks),
)
for _key, _figure, _statement, _paper, _tolerance, _on_mesh in SECTION5:
    claim(_key, _figure, _statement, _paper, _tolerance, slow=True)(partial(_on_mesh, "coarse"))
