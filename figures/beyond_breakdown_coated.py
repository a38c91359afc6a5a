"""Beyond the paper: the failure type of Fig. 1 over (t^e, Ē_B0) for the coated balloons of Fig. 7.

Voltage control at P̄ = 0 (top) and 0.06 (bottom), t^d = 0.9, μ^e/μ^d = 10, Gent 97.2, breakdown field
Ē_B = Ē_B0 λ_i^k with k = 0 (left) and 1 (right).  Colours: the type from the radial solution (Fig. 1:
I breakdown before the snap-through, II the snap-through carries the balloon past breakdown, III it survives,
"locking" the jump reaches the Gent locking stretch without a stiffened equilibrium and without breakdown);
black solid: the field at the snap-through (I|II), dashed: the largest field of the jump (II|III or locking).
Magenta: the largest field before the first bifurcation when it precedes the snap-through (modes 1..11, then
12..60 before that threshold, grounded-interface reading): above it (hatched) the balloon bifurcates before it
breaks down, below it breaks down first ("breakdown before bifurcation").  Each column is one pipeline scene
(`reproduction.physics.breakdown`: the thresholds of a path bound every type, so one path gives the whole column).
"""

import dataclasses
import math
import sys

import numpy as np

from figures import markers
from figures.output import STORE, save_figure, write_scenes, write_table
from reproduction import paper, pipeline
from reproduction.physics import breakdown, controls
from reproduction.scene import PAPER_GENT, Geometry, Loading, Material, Scene

NAME = "beyond_breakdown_coated"
TD, MU_RATIO = 0.9, 10.0
TE = tuple(np.round(np.linspace(0.80, 1.0, 9), 4).tolist())
PRESSURES = (0.0, 0.06)
EXPONENTS = (0.0, 1.0)
#: Cell edges of Ē_B0 in the diagrams (each cell coloured by the type at its geometric centre).
FIELDS = np.geomspace(0.3, 300.0, 401)
RADIAL_TYPES = ("I", "II", "III", "locking")
COLOURS = ("tab:red", "tab:orange", "tab:green", "tab:purple")


def scene(geometry: Geometry, material: Material, P: float, name: str) -> Scene:
    """The voltage-controlled path at P̄ whose limit points and bifurcations bound the breakdown types."""
    return Scene(geometry, material, Loading(control="V", P=P), asks=("limit_points", "stability"),
                 stability=paper.THRESHOLDS, name=name)


def rows_of(name: str, cases, axis: str) -> tuple[list[tuple[dict, breakdown.BreakdownLimits]], list[Scene]]:
    """(row, thresholds) per (P̄, k, case) of figure `name`: the critical breakdown fields of the case's path
    (`breakdown.breakdown_limits`, with its first bifurcation); `cases`: (value of `axis`, geometry, material)."""
    scenes = [scene(g, mat, P, f"{name} {axis}={x:g} P={P:g}") for P in PRESSURES for x, g, mat in cases]
    answers = pipeline.run_many(scenes, STORE, label=name)
    rows = []
    for s, answer, (x, g, mat) in zip(scenes, answers, [c for _ in PRESSURES for c in cases]):
        first = answer["stability"]["extension"]["critical"]
        path = controls.scene_path(s, "extension")
        for k in EXPONENTS:
            ld = Loading(control="V", P=s.loading.P, breakdown_exponent=k)
            found = breakdown.breakdown_limits(path, ld, g, mat, first)
            fields = found.to_dict()
            rows.append(({"P": s.loading.P, "k": k, axis: x, "lambda_snap": found.snap["lambda_i"],
                          "V_snap": found.snap["V"], "lambda_target": found.target,
                          "E_before_snap": fields["before_snap"], "E_over_jump": fields["over_jump"],
                          "m_bifurcation": first["m"] if first else None,
                          "lambda_bifurcation": first["lambda_i"] if first else None,
                          "E_before_bifurcation": fields["before_bifurcation"]}, found))
    return rows, scenes


def draw(name: str, entries: list[tuple[dict, breakdown.BreakdownLimits]], axis: str, label: str, title: str) -> None:
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(len(PRESSURES), len(EXPONENTS), figsize=(11, 9), sharex=True, sharey=True)
    for i, P in enumerate(PRESSURES):
        for j, k in enumerate(EXPONENTS):
            ax = axes[i, j]
            chosen = sorted(((r, f) for r, f in entries if r["P"] == P and r["k"] == k), key=lambda e: e[0][axis])
            sel = [r for r, _ in chosen]
            # the Fig. 1 type, bifurcations aside (they are the hatching)
            radial_only = [dataclasses.replace(f, before_bifurcation=math.nan) for _, f in chosen]
            x = np.array([r[axis] for r in sel])
            edges = np.concatenate([[x[0] - (x[1] - x[0]) / 2], (x[1:] + x[:-1]) / 2, [x[-1] + (x[-1] - x[-2]) / 2]])
            kinds = np.array([[RADIAL_TYPES.index(breakdown.failure_type(f, E)) for f in radial_only]
                              for E in np.sqrt(FIELDS[1:] * FIELDS[:-1])])
            ax.pcolormesh(edges, FIELDS, kinds, cmap=ListedColormap(COLOURS), vmin=-0.5, vmax=3.5, alpha=0.45,
                          shading="flat")
            col = lambda key: np.array([np.nan if r[key] is None else r[key] for r in sel], float)
            ax.plot(x, col("E_before_snap"), "k-o", ms=3, label="field at the snap-through (I | II)")
            ax.plot(x, col("E_over_jump"), "k--s", ms=3, label="largest field of the jump")
            first = col("E_before_bifurcation")
            if np.isfinite(first).any():
                ax.plot(x, first, "-^", color="magenta", ms=4, label="field at the first bifurcation")
                ax.fill_between(x, np.where(np.isfinite(first), first, np.nan), FIELDS[-1], hatch="//",
                                facecolor="none", edgecolor="magenta", lw=0, label="bifurcation before breakdown")
            ax.set_yscale("log")
            ax.set_ylim(FIELDS[0], FIELDS[-1])
            ax.set_title(f"$\\overline{{P}} = {P:g}$, $\\overline{{E}}_B = \\overline{{E}}_{{B0}}\\lambda_i^{{{k:g}}}$"
                         f"; {title}", fontsize=9)
            markers.finish(ax, xlabel=label, ylabel=r"$\overline{E}_{B0}$")
    handles = {}
    for ax in axes.flat:  # the lines of every panel, once (a panel may have no bifurcation before the snap)
        for h, l in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(l, h)
    patches = [Patch(color=c, alpha=0.45) for c in COLOURS]
    names = [f"type {t}" if t != "locking" else "snap to locking" for t in RADIAL_TYPES]
    fig.legend(list(handles.values()) + patches, list(handles) + names, loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    save_figure(fig, name)
    plt.close(fig)


def main(argv=None):
    cases = [(te, Geometry(TD, te), Material(mu_ratio=MU_RATIO)) for te in TE]
    entries, scenes = rows_of(NAME, cases, "te")
    draw(NAME, entries, "te", "$t^e$", f"$t^d = {TD:g}$, $\\mu^e/\\mu^d = {MU_RATIO:g}$")
    write_table(NAME, [row for row, _ in entries], {
        "figure": "beyond the paper: breakdown types (Fig. 1) of the coated balloons of Fig. 7", "td": TD,
        "mu_ratio": MU_RATIO, "Gd=Ge": PAPER_GENT, "control": "V at fixed P", "P": list(PRESSURES),
        "breakdown": "E_B = E_B0 lambda_i^k at the inner electrode, k in " + str(list(EXPONENTS)),
        "E_before_snap": "largest E/lambda_i^k from the start to the snap-through (type I below)",
        "E_over_jump": "largest E/lambda_i^k of the jump at the snap's loads (type II below; above: III, or "
                       "locking where lambda_target is empty)",
        "E_before_bifurcation": "largest E/lambda_i^k up to the first bifurcation when it precedes the snap "
                                "(empty otherwise); modes 1..11 then 12..60, grounded-interface",
        "a point": "the scene of its column with loading.breakdown = E_B0, breakdown_exponent = k: its stability "
                   "answer's failure type is 'bifurcation' where hatched, 'breakdown before bifurcation' below the "
                   "magenta line, else the colour's"})
    write_scenes(NAME, scenes)


if __name__ == "__main__":
    main(sys.argv[1:])
