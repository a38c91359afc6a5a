"""Fig. 12: the extension branch of the DE monolayer (t^e = 1, t^d = 0.9, V̄ = 0.3): P̄ against A for both
signs of delta A along the m = 1 (necking) mode; x: the impedance threshold.  About 1 min (coarse mesh)."""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from figures import postbuckling as fp
from figures.markers import mark
from figures.output import save_figure, write_table

NAME = "fig12"


def main(argv=None):
    mesh = fp.mesh_name(argv)
    case, critical, runs = fp.imperfect_branches(1.0, "extension", mesh)
    fig, ax = plt.subplots(figsize=(4.5, 4))
    rows = []
    for delta, (result, _) in runs.items():
        rows += fp.branch_rows(f"te=1 extension dA={delta:+.0e}", result)
        ax.plot(result.branch.column("A_signed"), result.branch.column("P"), color="tab:green")
    mark(ax, 0.0, critical["P"], "compression", colour="tab:green")  # the paper's x (caption of Fig. 12)
    ax.set_xlabel("$A$")
    ax.set_ylabel(r"$\overline{P}$")
    ax.grid(alpha=0.3)
    save_figure(fig, NAME)
    write_table(NAME, rows, {"figure": "Fig. 12", "te": 1, "td": 0.9, "V": 0.3, "mesh": mesh,
                             "impedance_threshold": critical})


if __name__ == "__main__":
    main(sys.argv[1:])
