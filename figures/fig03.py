"""Fig. 3: inflation and buckling of elastic monolayers (V̄ = 0, t^d = 1), thick, moderately thick and thin.

Upper row: P̄(λ_i) with × at the first bifurcation in compression (modes 1..60) and • at the limit points of
P̄ (snap-through); lower row: the section of the balloon at the onset of buckling, drawn with a finite amplitude
of the incremental displacement.  The paper does not give the three t^e; we take t^e = 0.4 (thick: the
thickness-independent wrinkling of the inner face, Fig. 4), 0.6 (moderately thick: m = 2) and 0.9 (thin).
"""

import sys

import numpy as np

from figures import markers
from reproduction import thresholds as modes
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import radial, stability
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig03"
CASES = {"a (thick)": 0.4, "b (moderately thick)": 0.6, "c (thin)": 0.9}
MODES = modes.PAPER_MODES + modes.MORE_MODES
GENT = Material()


def scene(te: float) -> Scene:
    return Scene(Geometry(1.0, te), GENT, Loading(control="P", V=0.0), asks=("fundamental", "limit_points", "stability"),
                 stability=StabilitySettings(modes=MODES, side="compression"), name=f"{NAME} t^e={te:g}")


def compute(te: float) -> dict:
    """Loading curve, limit points, compression threshold and its mode shape for one wall."""
    g = Geometry(1.0, te)
    path = stability.loading_path(g, GENT, "P", 0.0, "compression")
    critical = modes.thresholds([path])[2][0]
    lo, hi = radial.stretch_range(g, GENT)
    lam = np.concatenate([np.linspace(critical.lambda_i, 1.0, 60), np.geomspace(1.0, hi * 0.999, 400)[1:]])
    return {"te": te, "lambda_i": lam, "P": radial.loading_curve(g, GENT, "P", 0.0, lam),
            "limits": radial.pressure_limit_points(0.0, g, GENT), "critical": critical,
            "shape": modes.mode_shape(path, critical.lambda_i, critical.m)}


def main(argv=None):
    import matplotlib.pyplot as plt

    results = dict(zip(CASES, sweep(compute, list(CASES.values()), NAME)))
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.5), gridspec_kw={"height_ratios": [1.3, 1]})
    rows = []
    for col, (label, res) in enumerate(results.items()):
        ax, c = axes[0, col], res["critical"]
        ax.plot(res["lambda_i"], res["P"], "k-", lw=1.2)
        markers.mark(ax, c.lambda_i, c.P, "compression")
        for lp in res["limits"]:
            markers.mark(ax, lp.lambda_i, lp.P, "snap")
        ax.set_title(f"({label}) $t^e = {res['te']:g}$", fontsize=10)
        markers.finish(ax)
        markers.draw_shape(axes[1, col], res["shape"], title=f"m = {c.m} at $\\lambda_i^c$ = {c.lambda_i:.4f}")
        rows += [{"series": "curve", "te": res["te"], "lambda_i": x, "P": y} for x, y in zip(res["lambda_i"], res["P"])]
        rows.append({"series": "buckling", "te": res["te"], "lambda_i": c.lambda_i, "P": c.P, "m": c.m,
                     "outer_over_inner_U_r": res["shape"].surface_ratio()})
        rows += [{"series": f"snap-{lp.kind}", "te": res["te"], "lambda_i": lp.lambda_i, "P": lp.P} for lp in res["limits"]]
    markers.marker_legend(axes[0, 0], ("compression", "snap"), fontsize=8, loc="lower right")
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 3", "td": 1.0, "V": 0.0, "Gd=Ge": 97.2, "te": list(CASES.values()),
                             "modes": f"{MODES[0]}..{MODES[-1]}", "shape_amplitude": markers.SHAPE_AMPLITUDE})
    write_scenes(NAME, [scene(te) for te in CASES.values()])


if __name__ == "__main__":
    main(sys.argv[1:])
