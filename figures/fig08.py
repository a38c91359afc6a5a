"""Fig. 8: pressure-controlled inflation of bilayers at V̄ = 0.3, t^d = 0.9, μ^e/μ^d = 10, t^e = 0.9, 0.95, 1.

Left: P̄(λ_i) with × (first bifurcation in compression, modes 1..60), • (limit points of P̄) and ■ (first bifurcation
in extension, modes 1..60); right: the buckled shapes at the compression thresholds.  Computed in both electrical
readings (docs/incremental.md); the figure draws the grounded-interface reading, the CSV has both.
"""

import sys

import numpy as np

from figures import markers
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import radial, stability
from reproduction import thresholds as modes
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig08"
TD, V, MU_RATIO = 0.9, 0.3, 10.0
CASES = (0.9, 0.95, 1.0)
COLOURS = {0.9: "tab:blue", 0.95: "tab:orange", 1.0: "tab:green"}
READINGS = ("grounded-interface", "passive-coating")
DRAWN = "grounded-interface"


def compute(item) -> dict:
    te, reading = item
    g, mat = Geometry(TD, te), Material(mu_ratio=MU_RATIO)
    paths = {side: stability.loading_path(g, mat, "P", V, side) for side in ("compression", "extension")}
    crit = {side: modes.thresholds([p], reading)[2][0] for side, p in paths.items()}
    out = {"te": te, "reading": reading, "critical": crit}
    if reading == DRAWN:
        lo, hi = radial.stretch_range(g, mat)
        lam = np.linspace(crit["compression"].lambda_i, min(hi * 0.999, 7.0), 500)
        out.update(lambda_i=lam, P=radial.loading_curve(g, mat, "P", V, lam),
                   limits=radial.pressure_limit_points(V, g, mat),
                   shape=modes.mode_shape(paths["compression"], crit["compression"].lambda_i,
                                          crit["compression"].m, reading))
        e = crit["extension"]
        if e is not None:
            out["extension_shape"] = modes.mode_shape(paths["extension"], e.lambda_i, e.m, reading)
    return out


def main(argv=None):
    import matplotlib.pyplot as plt

    results = sweep(compute, [(te, r) for te in CASES for r in READINGS], NAME)
    fig = plt.figure(figsize=(11, 6.5), layout="constrained")
    grid = fig.add_gridspec(len(CASES), 3)
    ax = fig.add_subplot(grid[:, :2])
    rows = []
    for k, res in enumerate(r for r in results if r["reading"] == DRAWN):
        te, c, e = res["te"], res["critical"]["compression"], res["critical"]["extension"]
        ax.plot(res["lambda_i"], res["P"], color=COLOURS[te], label=f"$t^e = {te:g}$")
        markers.mark(ax, c.lambda_i, c.P, "compression", colour=COLOURS[te])
        for lp in res["limits"]:
            markers.mark(ax, lp.lambda_i, lp.P, "snap", colour=COLOURS[te])
            rows.append({"series": f"snap-{lp.kind}", "te": te, "lambda_i": lp.lambda_i, "P": lp.P})
        if e is not None:
            markers.mark(ax, e.lambda_i, e.P, "extension", colour=COLOURS[te])
        markers.draw_shape(fig.add_subplot(grid[k, 2]), res["shape"],
                           title=f"$t^e = {te:g}$: m = {c.m}, $\\overline{{P}}$ = {c.P:.3f}")
        rows += [{"series": "curve", "te": te, "lambda_i": x, "P": y} for x, y in zip(res["lambda_i"], res["P"])]
    for res in results:
        for side, point in res["critical"].items():
            rows.append({"series": side, "reading": res["reading"], "te": res["te"],
                         "lambda_i": point.lambda_i if point else np.nan, "P": point.P if point else np.nan,
                         "m": point.m if point else -1})
    ax.set_ylim(-1.0, 1.6)
    ax.legend(fontsize=8, loc="upper right")
    markers.finish(ax)
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 8", "td": TD, "V": V, "mu_ratio": MU_RATIO, "Gd=Ge": 97.2,
                             "te": list(CASES), "modes": "1..60", "drawn_reading": DRAWN,
                             "extension": "first bifurcation m >= 1 along P-control upwards (m = -1: none)"})
    write_scenes(NAME, [Scene(Geometry(TD, te), Material(mu_ratio=MU_RATIO), Loading(control="P", V=V),
                              asks=("fundamental", "limit_points", "stability"),
                              stability=StabilitySettings(modes=modes.PAPER_MODES + modes.MORE_MODES, electrical=r),
                              name=f"{NAME} t^e={te:g} {r}") for te in CASES for r in READINGS])


if __name__ == "__main__":
    main(sys.argv[1:])
