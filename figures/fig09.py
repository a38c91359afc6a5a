"""Fig. 9: post-buckling in compression, P̄ against the signed amplitude A (Section 5.3).

V̄ = 0.3, mu^e/mu^d = 10, t^d = 0.9, t^e = 0.9, 0.95, 1 (blue, orange, green), both signs of the imperfection
delta A = +-1e-5 R_o along the critical mode of the impedance analysis; x: the impedance threshold; o: the first
singular point of a branch, where the continuation stopped or turned a sharp corner (on the default and paper
meshes the t^e = 0.9, +delta A branch meets one at A = 0.125-0.127, where the inner face of the equatorial
protrusion creases: docs/postbuckling.md; the table's parameters say where).
Time on this machine (2 shared cores): about 3 min with the coarse mesh (default), `--mesh paper` (or
REPRODUCTION_MESH=paper) runs the authors' resolution (see benchmarks/bench_continuation.py for its cost).
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from figures import postbuckling as fp
from figures.markers import mark
from figures.output import save_figure, write_table

NAME = "fig09"
CASES = (0.9, 0.95, 1.0)


def main(argv=None):
    mesh = fp.mesh_name(argv)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    rows, thresholds, ends = [], {}, {}
    for te in CASES:
        case, critical, runs = fp.imperfect_branches(te, "compression", mesh)
        thresholds[f"te={te:g}"] = critical
        for delta, (result, _) in runs.items():
            label = f"te={te:g} dA={delta:+.0e}"
            rows += fp.branch_rows(label, result)
            A, P = result.branch.column("A_signed"), result.branch.column("P")
            ax.plot(A, P, color=fp.COLOURS[te], label=f"$t^e={te:g}$" if delta > 0 else None)
            singular = fp.first_singular_point(result)
            if singular is not None:  # where the inner face creases on the finer meshes (docs/postbuckling.md)
                ends[label] = singular
                ax.plot(singular["A_signed"], singular["P"], "o", mfc="none", color=fp.COLOURS[te])
        mark(ax, 0.0, critical["P"], "compression", colour=fp.COLOURS[te])
    ax.set_xlabel("$A$")
    ax.set_ylabel(r"$\overline{P}$")
    ax.legend()
    ax.grid(alpha=0.3)
    save_figure(fig, NAME)
    write_table(NAME, rows, {"figure": "Fig. 9", "V": 0.3, "mu_ratio": 10, "td": 0.9, "mesh": mesh,
                             "delta_A": 1e-5, "impedance_thresholds": thresholds, "singular_points": ends})


if __name__ == "__main__":
    main(sys.argv[1:])
