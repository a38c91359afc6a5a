"""Fig. 5: inflation and buckling of the thin DE monolayer (t^e = 1, t^d = 0.9) at fixed V̄ = 0.1 and 0.3.

P̄(λ_i) with × (first bifurcation in compression, modes 1..60), • (limit points of P̄: snap-through) and ■ (first
bifurcation in extension, modes 1..60).  Insets: the buckled shape at the compression threshold, and the section at
necking (m = 1, drawn at an amplitude where the thinning is visible).  The DE monolayer has no coating, so the two
electrical readings of docs/incremental.md coincide.
"""

import sys

import numpy as np

from figures import markers
from reproduction import thresholds as modes
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import radial, stability
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig05"
GEOMETRY = Geometry(0.9, 1.0)
VOLTAGES = (0.1, 0.3)
GENT = Material()


def compute(V: float) -> dict:
    paths = {side: stability.loading_path(GEOMETRY, GENT, "P", V, side) for side in ("compression", "extension")}
    crit = {side: modes.thresholds([p])[2][0] for side, p in paths.items()}
    lo, hi = radial.stretch_range(GEOMETRY, GENT)
    start = crit["compression"].lambda_i
    lam = np.concatenate([np.linspace(start, 1.3, 80), np.linspace(1.3, hi * 0.999, 400)[1:]])
    shapes = {side: modes.mode_shape(paths[side], c.lambda_i, c.m) for side, c in crit.items() if c is not None}
    limits = radial.pressure_limit_points(V, GEOMETRY, GENT)
    # the snap-through jumps from the pressure maximum to the stiffened state at the same pressure
    _, target = radial.snap_through(V, GEOMETRY, GENT)
    return {"V": V, "lambda_i": lam, "P": radial.loading_curve(GEOMETRY, GENT, "P", V, lam), "critical": crit,
            "shapes": shapes, "limits": limits, "snap_target": float(target), "lambda_V": paths["compression"].start}


def main(argv=None):
    import matplotlib.pyplot as plt

    results = sweep(compute, list(VOLTAGES), NAME)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    rows = []
    for ax, res in zip(axes, results):
        ax.plot(res["lambda_i"], res["P"], "k-", lw=1.2)
        c, e = res["critical"]["compression"], res["critical"]["extension"]
        markers.mark(ax, c.lambda_i, c.P, "compression")
        for lp in res["limits"]:
            markers.mark(ax, lp.lambda_i, lp.P, "snap")
        if e is not None:
            markers.mark(ax, e.lambda_i, e.P, "extension")
        ax.set_title(f"$\\overline{{V}} = {res['V']:g}$, $t^d = 0.9$, $t^e = 1$", fontsize=10)
        markers.finish(ax)
        inset = ax.inset_axes([0.22, 0.5, 0.3, 0.42])
        markers.draw_shape(inset, res["shapes"]["compression"], title=f"× m = {c.m}")
        if e is not None:
            inset = ax.inset_axes([0.5, 0.5, 0.3, 0.42])
            shape = res["shapes"]["extension"]
            amp = markers.necking_amplitude(shape) if e.m == 1 else markers.SHAPE_AMPLITUDE
            markers.draw_shape(inset, shape, amplitude=amp, title=f"■ m = {e.m}")
        V = res["V"]
        rows += [{"series": "curve", "V": V, "lambda_i": x, "P": y} for x, y in zip(res["lambda_i"], res["P"])]
        rows.append({"series": "compression", "V": V, "lambda_i": c.lambda_i, "P": c.P, "m": c.m})
        rows += [{"series": f"snap-{lp.kind}", "V": V, "lambda_i": lp.lambda_i, "P": lp.P} for lp in res["limits"]]
        rows.append({"series": "snap-target", "V": V, "lambda_i": res["snap_target"], "P": res["limits"][0].P})
        rows.append({"series": "lambda_V", "V": V, "lambda_i": res["lambda_V"], "P": 0.0})
        rows.append({"series": "extension", "V": V, "lambda_i": e.lambda_i if e else float("nan"),
                     "P": e.P if e else float("nan"), "m": e.m if e else ""})
    markers.marker_legend(axes[1], fontsize=8, loc="center right")
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 5", "td": 0.9, "te": 1.0, "Gd": 97.2, "V": list(VOLTAGES),
                             "modes": "1..60", "snap-target": "stiffened equilibrium at the pressure maximum",
                             "extension": "first bifurcation along P-control from lambda_V upwards (NaN: none)"})
    write_scenes(NAME, [Scene(GEOMETRY, GENT, Loading(control="P", V=V), asks=("fundamental", "limit_points", "stability"),
                              stability=StabilitySettings(modes=modes.PAPER_MODES + modes.MORE_MODES), name=f"{NAME} V={V:g}")
                        for V in VOLTAGES])


if __name__ == "__main__":
    main(sys.argv[1:])
