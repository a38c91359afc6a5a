"""What Figs. 9-13 share: the post-buckling cases, their saved branches, the impedance markers, the sections.

Resolution: `REPRODUCTION_MESH` = coarse (default), default or paper (the authors' 28k DOFs at t^e = 0.9),
or `--mesh` on a figure module's command line.  Branches are saved under figures/out/branches/ and resumed,
so a figure that needs a branch another one computed (Fig. 10 and Fig. 9) reads it instead of recomputing.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from figures.markers import LAYER_COLOURS as PAPER_LAYER_COLOURS
from figures.output import OUT
from reproduction.fem import mesh as fem_mesh
from reproduction.fem import postbuckling as pb

COLOURS = {0.9: "tab:blue", 0.95: "tab:orange", 1.0: "tab:green"}
LAYER_COLOURS = {fem_mesh.DE: PAPER_LAYER_COLOURS["de"], fem_mesh.ELASTIC: PAPER_LAYER_COLOURS["elastic"]}


def mesh_name(argv=None) -> str:
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--mesh", default=os.environ.get("REPRODUCTION_MESH", "coarse"),
                        choices=tuple(fem_mesh.DENSITIES))
    return parser.parse_known_args(argv)[0].mesh


def branch_path(case: pb.Case, delta: float):
    return OUT / "branches" / f"te{case.te:g}-{case.side}-{case.mesh}-dA{delta:+.0e}"


# How far a branch is followed: |A| <= Case.A_max (0.3), except the -delta A branch of t^e = 0.9, followed until
# its poles touch (Section 5.3: "the two poles collapse until we reach the self-contacting configuration")
REACH = {(0.9, "compression", -1): 1.0}


def imperfect_branches(te: float, side: str, mesh: str, deltas=(pb.DELTA_A, -pb.DELTA_A)):
    """{delta A: (Result, problem)} for one case, computed or read from figures/out/branches/."""
    case = pb.Case(te=te, side=side, mesh=mesh)
    critical = pb.critical_mode(case)
    out = {}
    for delta in deltas:
        reach = pb.Case(te=te, side=side, mesh=mesh, A_max=REACH.get((te, side, int(np.sign(delta))), case.A_max))
        result, problem = pb.imperfect_run(reach, delta, path=branch_path(case, delta), critical=critical)
        out[delta] = (result, problem)
    return case, critical, out


def first_singular_point(result) -> dict | None:
    """The first point of a branch where the path could not be followed smoothly: a corner turned below the
    checked step (event "sharp") or the end of a run that stopped on "step too small"; None if neither."""
    for index, point in enumerate(result.branch.points):
        if point.data.get("event") == "sharp":
            return {"index": index, "P": point.p, "A_signed": point.data["A_signed"], "kind": "sharp corner"}
    if result.status.startswith("step too small"):
        point = result.branch[-1]
        return {"index": len(result.branch) - 1, "P": point.p, "A_signed": point.data["A_signed"],
                "kind": "stop", **result.branch.parameters.get("end", {})}
    return None


def branch_rows(label: str, result) -> list[dict]:
    keep = ("P", "A_signed", "A", "lambda_i_min", "lambda_i_max", "lambda_bar", "cavity_volume", "energy",
            "eig0", "eig1", "event", "ds", "newton")
    return [{"branch": label, **{k: row.get(k) for k in keep}} for row in result.branch.rows()]


def picks(result, amplitudes) -> list[int]:
    """Indices of the points nearest to the given |A| (after the first fold, i.e. on the bifurcated branch)."""
    A = result.branch.column("A")
    return [int(np.argmin(np.abs(A - a))) for a in amplitudes if a <= np.nanmax(A)]


def draw_section(ax, problem, x, vmax=None, colorbar=True):
    """The deformed section: |u|/R_o on the left half (mirrored), the layers on the right (paper's style)."""
    from matplotlib.collections import PolyCollection
    import matplotlib.tri as mtri

    s = pb.deformed_section(problem, x)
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
