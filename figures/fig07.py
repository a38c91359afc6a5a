"""Fig. 7: voltage-controlled inflation of bilayers (t^d = 0.9) at P̄ = 0 (top) and 0.06 (bottom).

Left: V̄(λ_i) at μ^e/μ^d = 10 for balloons A (t^e = 1), B (0.95), C (0.85); • the limit points of V̄ (snap-through),
■ the necking threshold (first m = 1 bifurcation along the path) in the "passive-coating" reading, □ the first m = 1
bifurcation in the "grounded-interface" reading (docs/incremental.md; the two coincide for A, which has no coating).
Right: the phase diagram in t^e and log10(μ^e/μ^d): necking occurs where t^e exceeds the critical t^e_c (passive
coating; in the grounded reading an m = 1 bifurcation exists near the snap-through for every t^e, see
docs/reproduction.md).
"""

import sys

import numpy as np

from figures import markers
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import radial, stability
from reproduction import thresholds as modes
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig07"
TD = 0.9
PRESSURES = (0.0, 0.06)
BALLOONS = {"A": 1.0, "B": 0.95, "C": 0.85}
COLOURS = {"A": "k", "B": "tab:blue", "C": "tab:red"}
MU_RATIO = 10.0
LOG_MU = np.round(np.linspace(-1.0, 1.0, 5), 3)
READINGS = ("passive-coating", "grounded-interface")


def balloon(item) -> list[dict]:
    """Curve, limit points and the m = 1 threshold of one balloon at one pressure, both readings."""
    P, name = item
    g, mat = Geometry(TD, BALLOONS[name]), Material(mu_ratio=MU_RATIO)
    path = stability.loading_path(g, mat, "V", P, "extension")
    lam = np.linspace(path.start, min(path.end, 7.0), 500)
    rows = [{"series": "curve", "P": P, "balloon": name, "te": g.te, "lambda_i": x, "V": v}
            for x, v in zip(lam, radial.loading_curve(g, mat, "V", P, lam))]
    rows += [{"series": f"snap-{lp.kind}", "P": P, "balloon": name, "te": g.te, "lambda_i": lp.lambda_i, "V": lp.V}
             for lp in radial.voltage_limit_points(P, g, mat)]
    for reading in READINGS:
        points = stability.critical_points(path, range(1, 12), electrical=reading)
        neck = points[0]
        rows.append({"series": f"necking-{reading}", "P": P, "balloon": name, "te": g.te, "lambda_i": neck.lambda_i,
                     "V": neck.V, "m": 1})
        # the first bifurcation of any of the paper's modes (short-wave wrinkling can precede the snap-through)
        first = stability.marginal(points, path)
        if first is not None:
            rows.append({"series": f"first-bifurcation-m1..11-{reading}", "P": P, "balloon": name, "te": g.te,
                         "lambda_i": first.lambda_i, "V": first.V, "m": first.m})
    return rows


def boundary(item) -> dict:
    """The critical t^e_c(μ^e/μ^d, P̄) of the phase diagram (passive-coating reading)."""
    P, log_mu = item
    te_c = modes.critical_coating(TD, 10.0 ** log_mu, P, "passive-coating")
    return {"series": "phase-boundary", "P": P, "log10_mu_ratio": log_mu, "te_c": te_c}


def main(argv=None):
    import matplotlib.pyplot as plt

    curves = [r for part in sweep(balloon, [(P, n) for P in PRESSURES for n in BALLOONS], f"{NAME} curves")
              for r in part]
    phase = sweep(boundary, [(P, float(x)) for P in PRESSURES for x in LOG_MU], f"{NAME} phase diagram")
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    for row, P in enumerate(PRESSURES):
        ax = axes[row, 0]
        for name in BALLOONS:
            sel = lambda s: [r for r in curves if r["P"] == P and r["balloon"] == name and r["series"] == s]
            c = sel("curve")
            ax.plot([r["lambda_i"] for r in c], [r["V"] for r in c], color=COLOURS[name],
                    label=f"{name}: $t^e = {BALLOONS[name]:g}$")
            for s in ("snap-maximum", "snap-minimum"):
                for r in sel(s):
                    markers.mark(ax, r["lambda_i"], r["V"], "snap", colour=COLOURS[name])
            for r in sel("necking-passive-coating"):
                markers.mark(ax, r["lambda_i"], r["V"], "extension", colour=COLOURS[name])
            if name != "A":
                for r in sel("necking-grounded-interface"):
                    ax.plot(r["lambda_i"], r["V"], "s", mfc="none", mec=COLOURS[name], ms=9)
        ax.plot([], [], "ks", mfc="none", label="m = 1, grounded-interface reading")
        ax.set_title(f"$\\overline{{P}} = {P:g}$, $t^d = 0.9$, $\\mu^e/\\mu^d = 10$", fontsize=10)
        ax.legend(fontsize=7)
        markers.finish(ax, ylabel=r"$\overline{V}$")
        ax = axes[row, 1]
        sel = [r for r in phase if r["P"] == P]
        te_c = np.array([r["te_c"] for r in sel])
        ax.fill_betweenx(LOG_MU, te_c, 1.0, color="tab:red", alpha=0.25, label="necking")
        ax.fill_betweenx(LOG_MU, 0.9, te_c, color="tab:green", alpha=0.2, label="no necking")
        ax.plot(te_c, LOG_MU, "k-o", ms=3, label="$t^e_c$ (passive coating)")
        ax.plot([1.0], [1.0], "ks", ms=8, clip_on=False)
        ax.annotate("A", (1.0, 1.0), xytext=(-12, -12), textcoords="offset points")
        ax.plot([0.95], [1.0], "s", color="tab:blue", ms=8, clip_on=False)
        ax.annotate("B", (0.95, 1.0), xytext=(4, -12), textcoords="offset points")
        ax.set_xlim(0.9, 1.0)
        ax.set_title(f"$\\overline{{P}} = {P:g}$; $t^e_c = {te_c[np.argmin(np.abs(LOG_MU))]:.4f}$ at "
                     "$\\mu^e = \\mu^d$", fontsize=10)
        ax.legend(fontsize=7, loc="lower left")
        markers.finish(ax, xlabel="$t^e$", ylabel=r"$\log_{10}(\mu^e/\mu^d)$")
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, curves + phase, {
        "figure": "Fig. 7", "td": TD, "mu_ratio": MU_RATIO, "Gd=Ge": 97.2, "P": list(PRESSURES), "balloons": BALLOONS,
        "necking": "first m = 1 root along V-control from V = 0 (NaN: none), both electrical readings",
        "first-bifurcation": "first root of any mode 1..11 along the same path (the paper's search)",
        "phase-boundary": "t^e where the largest m = 1 bifurcation function along the path is 0 (passive-coating)",
        "log10_mu_ratio": LOG_MU.tolist()})
    scenes = [Scene(Geometry(TD, te), Material(mu_ratio=MU_RATIO), Loading(control="V", P=P),
                    asks=("fundamental", "limit_points", "stability"),
                    stability=StabilitySettings(modes=(1,), side="extension", electrical=reading),
                    name=f"{NAME} {name} P={P:g} {reading}")
              for P in PRESSURES for name, te in BALLOONS.items() for reading in READINGS]
    write_scenes(NAME, scenes)


if __name__ == "__main__":
    main(sys.argv[1:])
