"""Fig. 6: critical inner stretches of the DE monolayer (t^e = 1) against t^d at V̄ = 0.1 and 0.3.

Black solid: the marginal stability curve in compression (modes 1..11 as the paper; red dotted where a mode up to
60 comes first); black dashed: the snap-through (pressure maximum at fixed V̄); blue dot-dashed: λ_i^V, the stretch
under the voltage alone (P̄ = 0); magenta: the first bifurcation in extension (necking, m = 1), modes 1..11.
As in the paper the snap-through curve is drawn only for V̄ = 0.3 (it is in the CSV for both).
"""

import sys

import numpy as np

from figures import markers
from reproduction import thresholds as modes
from figures.output import save_figure, sweep, write_scenes, write_table
from reproduction import radial, stability
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings

NAME = "fig06"
TD = np.round(np.linspace(0.30, 0.98, 18), 4)
VOLTAGES = (0.1, 0.3)
CHUNKS = 6
GENT = Material()


def compute(item) -> list[dict]:
    V, tds = item
    geoms = [Geometry(float(td), 1.0) for td in tds]
    comp = [stability.loading_path(g, GENT, "P", V, "compression") for g in geoms]
    ext = [stability.loading_path(g, GENT, "P", V, "extension") for g in geoms]
    _, paper, overall = modes.thresholds(comp)
    table, critical = stability.marginal_sweep(ext, modes.PAPER_MODES)
    rows = []
    for j, (td, g) in enumerate(zip(tds, geoms)):
        snap, target = radial.snap_through(V, g, GENT)
        k = critical[j]
        neck_m = modes.PAPER_MODES[k] if k >= 0 else -1
        neck = table[j, k] if k >= 0 else np.nan
        rows.append({"V": V, "td": float(td), "lambda_V": comp[j].start,
                     "m_compression_1_11": paper[j].m, "lambda_compression_1_11": paper[j].lambda_i,
                     "m_compression_1_60": overall[j].m, "lambda_compression_1_60": overall[j].lambda_i,
                     "P_compression_1_60": overall[j].P,
                     "lambda_snap": snap.lambda_i, "P_snap": snap.P, "lambda_snap_target": target,
                     "m_extension": neck_m, "lambda_extension": neck,
                     "P_extension": float(radial.pressure(neck, V, g, GENT)) if k >= 0 else np.nan})
    return rows


def main(argv=None):
    import matplotlib.pyplot as plt

    # interleaved chunks: each holds thick and thin walls, so the two workers finish together
    items = [(V, list(TD[k::CHUNKS // 2])) for V in VOLTAGES for k in range(CHUNKS // 2)]
    rows = sorted((r for part in sweep(compute, items, NAME) for r in part), key=lambda r: (r["V"], r["td"]))
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    for ax, V in zip(axes, VOLTAGES):
        sel = [r for r in rows if r["V"] == V]
        td = np.array([r["td"] for r in sel])
        col = lambda key: np.array([r[key] for r in sel], float)
        ax.plot(td, col("lambda_compression_1_11"), "k-", lw=2, label="marginal stability (compression), m = 1..11")
        higher = col("m_compression_1_60") != col("m_compression_1_11")
        if higher.any():
            ax.plot(td, np.where(higher, col("lambda_compression_1_60"), np.nan), ":", marker=".", color="tab:red",
                    lw=2, label="over m = 1..60 where m > 11 comes first")
        ax.plot(td, col("lambda_V"), "-.", color="tab:blue", label=r"$\lambda_i^V$ ($\overline{P} = 0$)")
        if V == 0.3:
            ax.plot(td, col("lambda_snap"), "k--", label="snap-through")
        if np.isfinite(col("lambda_extension")).any():
            ax.plot(td, col("lambda_extension"), "-", color="magenta", label="necking (m = 1)")
        ax.set_title(f"$\\overline{{V}} = {V:g}$, $t^e = 1$", fontsize=10)
        ax.legend(fontsize=7)
        markers.finish(ax, xlabel="$t^d$", ylabel=r"$\lambda_i^c$")
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)
    write_table(NAME, rows, {"figure": "Fig. 6", "te": 1.0, "Gd": 97.2, "V": list(VOLTAGES),
                             "compression": "P-control from lambda_V downwards, modes 1..11 and 1..60",
                             "extension": "P-control from lambda_V upwards, modes 1..11 (m_extension -1: none)",
                             "snap": "pressure maximum; snap target: stiffened state at the same pressure"})
    write_scenes(NAME, [Scene(Geometry(float(td), 1.0), GENT, Loading(control="P", V=V),
                              asks=("fundamental", "limit_points", "stability"),
                              stability=StabilitySettings(modes=modes.PAPER_MODES + modes.MORE_MODES),
                              name=f"{NAME} V={V:g} t^d={td:g}") for V in VOLTAGES for td in TD])


if __name__ == "__main__":
    main(sys.argv[1:])
