"""Fig. 5: inflation and buckling of the thin DE monolayer (t^e = 1, t^d = 0.9) at fixed V̄ = 0.1 and 0.3.

P̄(λ_i) with × (first bifurcation in compression, modes 1..60), • (limit points of P̄: snap-through) and ■ (first
bifurcation in extension, modes 1..60).  Insets: the buckled shape at the compression threshold, and the section at
necking (m = 1, drawn at an amplitude where the thinning is visible).  The DE monolayer has no coating, so the two
electrical readings of docs/incremental.md coincide.
"""

import sys

import numpy as np

from figures import markers
from figures.output import results, save_figure, write_table
from reproduction import paper
from reproduction.physics import modes

NAME = "fig05"


def main(argv=None):
    import matplotlib.pyplot as plt

    runs = results(NAME)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    rows = []
    for ax, (scene, answers) in zip(axes, runs):
        V = scene.loading.V
        c, e = (answers["stability"][side]["critical"] for side in ("compression", "extension"))
        curve = answers["fundamental"]["curve"]
        lam, P = np.array(curve["lambda_i"], float), np.array(curve["P"], float)
        shown = lam >= c["lambda_i"]
        ax.plot(lam[shown], P[shown], "k-", lw=1.2)
        markers.mark(ax, c["lambda_i"], c["P"], "compression")
        limits, snap = answers["limit_points"]["limit_points"], answers["limit_points"]["snap"]
        for lp in limits:
            markers.mark(ax, lp["lambda_i"], lp["P"], "snap")
        if e is not None:
            markers.mark(ax, e["lambda_i"], e["P"], "extension")
        ax.set_title(f"$\\overline{{V}} = {V:g}$, $t^d = {scene.geometry.td:g}$, $t^e = 1$", fontsize=10)
        markers.finish(ax)
        inset = ax.inset_axes([0.22, 0.5, 0.3, 0.42])
        markers.draw_shape(inset, modes.mode_at(scene, "compression", c), title=f"× m = {c['m']}")
        if e is not None:
            inset = ax.inset_axes([0.5, 0.5, 0.3, 0.42])
            shape = modes.mode_at(scene, "extension", e)
            amp = markers.necking_amplitude(shape) if e["m"] == 1 else markers.SHAPE_AMPLITUDE
            markers.draw_shape(inset, shape, amplitude=amp, title=f"■ m = {e['m']}")
        rows += [{"series": "curve", "V": V, "lambda_i": x, "P": y} for x, y in zip(lam[shown], P[shown])]
        rows.append({"series": "compression", "V": V, "lambda_i": c["lambda_i"], "P": c["P"], "m": c["m"]})
        rows += [{"series": f"snap-{lp['kind']}", "V": V, "lambda_i": lp["lambda_i"], "P": lp["P"]} for lp in limits]
        rows.append({"series": "snap-target", "V": V, "lambda_i": snap["to"], "P": snap["load"]})
        rows.append({"series": "lambda_V", "V": V, "lambda_i": answers["stability"]["compression"]["start"], "P": 0.0})
        rows.append({"series": "extension", "V": V, "lambda_i": e["lambda_i"] if e else None,
                     "P": e["P"] if e else None, "m": e["m"] if e else ""})
    markers.marker_legend(axes[1], fontsize=8, loc="center right")
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 5", "td": paper.FIG5_TD, "te": 1.0, "V": list(paper.FIG5_VOLTAGES),
                             "modes": "1..11, and 12..60 before their threshold",
                             "snap-target": "stiffened equilibrium at the pressure maximum",
                             "extension": "first bifurcation along P-control from lambda_V upwards (empty: none)"})


if __name__ == "__main__":
    main(sys.argv[1:])
