"""What Figs. 9-13 share: the branches of the paper's post-buckling scenes, their table rows, the sections.

The scenes are the registry's (`reproduction.paper`); the branches come from the pipeline through the results
store, so a figure that needs a branch another one computed (Fig. 10 and Fig. 9) reads it back.  The mesh density is
`REPRODUCTION_MESH` (coarse by default, default or paper) or `--mesh` on a figure's command line.
"""

from __future__ import annotations

import numpy as np

from figures.markers import LAYER_COLOURS as PAPER_LAYER_COLOURS
from figures.output import STORE, write_scenes
from reproduction import paper, pipeline
from reproduction.fem.axisymmetric import analysis
from reproduction.fem.axisymmetric import mesh as fem_mesh
from reproduction.studies.postbuckling import STABILITY  # noqa: F401 -- what the n_unstable column counts, for the tables

COLOURS = {0.9: "tab:blue", 0.95: "tab:orange", 1.0: "tab:green"}
LAYER_COLOURS = {fem_mesh.DE: PAPER_LAYER_COLOURS["de"], fem_mesh.ELASTIC: PAPER_LAYER_COLOURS["elastic"]}


def figure_branches(name: str, mesh: str, scenes=None) -> list[tuple]:
    """(scene, side, impedance threshold, {signed delta A: BranchRun}) for each post-buckling scene of figure
    `name` (or of `scenes`, some of them), computed or read from the store; the figure's scenes go to
    figures/out/<name>.scenes.json.  What the store lacks of all the figure's scenes is first computed side by
    side (`studies.postbuckling.compute_runs`: one process per core)."""
    prefetch(paper.scenes(name, mesh))
    if scenes is None:
        scenes = paper.scenes(name, mesh)
        write_scenes(name, scenes)
    out = []
    for scene in scenes:
        if "postbuckling" not in scene.asks:
            continue
        for side in scene.loading.sides:
            runs = {run.delta_A: run for run in pipeline.branches(scene, side, STORE, quiet=False)}
            out.append((scene, side, pipeline.critical_of(scene, side, STORE), runs))
    return out


def prefetch(scenes) -> None:
    """The branches, critical modes and finite-element detections of `scenes` that the store lacks, computed side by
    side into it (`studies.postbuckling.compute_runs`)."""
    from reproduction.studies import postbuckling

    items = [(scene, side, pipeline.critical_of(scene, side, STORE) if "postbuckling" in scene.asks else None)
             for scene in scenes if scene.needs_finite_elements for side in scene.loading.sides]
    postbuckling.compute_runs(items, STORE, quiet=False)


def by_case(name: str, mesh: str, scenes=None) -> dict:
    """{(t^e, side): (impedance threshold, {signed delta A: BranchRun})}: a figure's branches (or those of some of
    its `scenes`), merged per case."""
    out = {}
    for scene, side, critical, runs in figure_branches(name, mesh, scenes):
        out.setdefault((scene.geometry.te, side), (critical, {}))[1].update(runs)
    return out


def branch_rows(label: str, result) -> list[dict]:
    keep = ("P", "A_signed", "A", "lambda_i_min", "lambda_i_max", "lambda_bar", "cavity_volume", "energy",
            "eig0", "eig1", "n_unstable", "event", "ds", "newton")
    return [{"branch": label, **{k: row.get(k) for k in keep}} for row in result.branch.rows()]


def picks(result, amplitudes) -> list[int]:
    """Indices of the points nearest to the given |A| (after the first fold, i.e. on the bifurcated branch)."""
    A = result.branch.column("A")
    return [analysis.nearest_point(result, a) for a in amplitudes if a <= np.nanmax(A)]


def draw_section(ax, problem, x, vmax=None, colorbar=True):
    """The deformed section: |u|/R_o on the left half (mirrored), the layers on the right (paper's style)."""
    import matplotlib.tri as mtri
    from matplotlib.collections import PolyCollection

    from reproduction.fem.axisymmetric.sections import deformed_section

    s = deformed_section(problem, x)
    pos = s["X"] + s["u"]
    mag = np.hypot(s["u"][:, 0], s["u"][:, 1])
    left = mtri.Triangulation(-pos[:, 0], pos[:, 1], s["triangles"])
    shade = ax.tripcolor(left, mag, shading="gouraud", cmap="viridis", vmin=0, vmax=vmax)
    polys = pos[s["triangles"]]
    ax.add_collection(PolyCollection(polys, facecolors=[LAYER_COLOURS[t] for t in s["layer"]], edgecolors="none"))
    ax.set_aspect("equal")
    reach = 1.05 * np.max(np.hypot(pos[:, 0], pos[:, 1]))
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.axis("off")
    if colorbar:
        ax.figure.colorbar(shade, ax=ax, fraction=0.046, pad=0.02, label=r"$\|u\|/R_o$")
    return shade


#: What the line styles and markers of Figs. 9-13 mean (`stability_legend`).
KEYS = {"stable": dict(ls="-", color="k", label="stable under pressure control (no negative eigenvalue)"),
        "unstable": dict(ls="--", color="k", label="unstable (n_unstable negative eigenvalues)"),
        "threshold": dict(marker="x", ms=8, mew=2, ls="none", color="k", label="threshold (impedance method)"),
        "singular": dict(marker="o", mfc="none", ls="none", color="k", label="first singular point (crease)"),
        "shown": dict(marker="o", ls="none", color="k", label="sections shown"),
        "fold": dict(marker="o", ms=7, ls="none", color="k", label="snap-through (limit point)")}


def stability_legend(ax, keys, extra=(), **kwargs):
    """The curves' own labels, then what each line style and marker in `keys` (of KEYS) means, then the `extra`
    handles (such as a key of the layer colours)."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    styles = [Line2D([], [], **KEYS[k]) for k in keys] + list(extra)
    ax.legend(handles=handles + styles, labels=labels + [h.get_label() for h in styles], **kwargs)


def draw_by_stability(ax, x, y, n_unstable, colour, label=None):
    """A curve solid where `n_unstable` is 0 (stable) and dashed where it is not, the two joined where they meet."""
    x, y, unstable = np.asarray(x, float), np.asarray(y, float), np.asarray(n_unstable, float) > 0
    for mask, style in ((~unstable, "-"), (unstable, "--")):
        joined = mask | np.concatenate([[False], mask[:-1]])  # each stretch keeps the point after it
        ax.plot(x, np.where(joined, y, np.nan), style, color=colour, label=label if style == "-" else None)


def draw_branch(ax, result, colour, label=None):
    """P̄ against the signed amplitude A: solid where the tangent under pressure control has no negative eigenvalue
    (stable), dashed where it has (the `n_unstable` column of the branch)."""
    draw_by_stability(ax, result.branch.column("A_signed"), result.branch.column("P"),
                      result.branch.column("n_unstable"), colour, label)
