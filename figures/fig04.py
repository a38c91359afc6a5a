"""Fig. 4: critical inner stretch λ_i^c of the Gent elastic monolayer (V̄ = 0, t^d = 1) against t^e.

Dashed: the first bifurcation of each mode m = 1..11 along the compression path (P̄ < 0 from the natural state);
bold: the marginal stability curve over those modes, as in the paper.  Red dotted: the first bifurcation over all
modes up to 60, drawn where a mode above 11 comes first (the thin end; the paper's search stops at 11).
"""

import sys

import numpy as np

from figures import markers
from reproduction import thresholds as modes
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import stability
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig04"
TE = np.concatenate([np.round(np.linspace(0.30, 0.96, 34), 4), [0.97, 0.98, 0.985, 0.99, 0.995]])
CHUNKS = 8
GENT = Material()


def compute(tes) -> list[dict]:
    """One row per t^e: λ_i^c(m) for m = 1..11, the paper's threshold and the threshold over modes up to 60."""
    paths = [stability.loading_path(Geometry(1.0, float(te)), GENT, "P", 0.0, "compression") for te in tes]
    table, paper, overall = modes.thresholds(paths)
    rows = []
    for te, row, p, o in zip(tes, table, paper, overall):
        out = {"te": float(te)}
        out.update({f"lambda_c_m{m}": v for m, v in zip(modes.PAPER_MODES, row)})
        out.update({"m_critical_1_11": p.m, "lambda_c_1_11": p.lambda_i, "P_c_1_11": p.P,
                    "m_critical_1_60": o.m, "lambda_c_1_60": o.lambda_i, "P_c_1_60": o.P})
        rows.append(out)
    return rows


def main(argv=None):
    import matplotlib.pyplot as plt

    # interleaved chunks: each holds thick and thin walls, so the two workers finish together
    chunks = [list(TE[k::CHUNKS]) for k in range(CHUNKS)]
    rows = sorted((r for part in sweep(compute, chunks, NAME) for r in part), key=lambda r: r["te"])
    te = np.array([r["te"] for r in rows])
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for m in modes.PAPER_MODES:
        y = np.array([r[f"lambda_c_m{m}"] for r in rows])
        if np.isfinite(y).any():
            ax.plot(te, y, "--", lw=0.8, color=plt.cm.viridis(m / 12))
            k = np.nanargmax(np.where(np.isfinite(y), te, np.nan))
            ax.annotate(f"{m}", (te[k], y[k]), fontsize=7, xytext=(3, 0), textcoords="offset points")
    ax.plot(te, [r["lambda_c_1_11"] for r in rows], "k-", lw=2.2, label="marginal stability, m = 1..11")
    higher = np.array([r["m_critical_1_60"] != r["m_critical_1_11"] for r in rows])
    if higher.any():
        first = max(0, np.argmax(higher) - 1)
        ax.plot(te[first:], [r["lambda_c_1_60"] for r in rows][first:], ":", color="tab:red", lw=2,
                label=f"over m = 1..60 (m > 11 first for $t^e \\geq$ {te[higher][0]:.3f})")
    ax.text(0.55, 0.64, "m = 1 never bifurcates", fontsize=8)
    ax.legend(fontsize=8, loc="upper left")
    markers.finish(ax, xlabel="$t^e$", ylabel=r"$\lambda_i^c$")
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 4", "td": 1.0, "V": 0.0, "Gd=Ge": 97.2, "path": "compression from lambda_i = 1",
                             "paper_modes": "1..11", "more_modes": "12..60 (searched before the 1..11 threshold)",
                             "scan_points": stability.SCAN_POINTS, "xtol": 1e-10})
    write_scenes(NAME, [Scene(Geometry(1.0, float(t)), GENT, Loading(control="P", V=0.0), asks=("stability",),
                              stability=StabilitySettings(modes=modes.PAPER_MODES + modes.MORE_MODES,
                                                          side="compression"), name=f"{NAME} t^e={t:g}") for t in TE])


if __name__ == "__main__":
    main(sys.argv[1:])
