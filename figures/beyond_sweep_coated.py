"""Beyond the paper, made by a sweep: which mode comes first, and where, over t^e x μ^e/μ^d for the coated DE balloon
of Fig. 7, by the impedance method, with a column of finite-element detections beside it.

Voltage control at P̄ = 0.06, t^d = 0.9, Gent 97.2 in both layers, the grounded-interface reading (an electrode at
r_m, as in the finite-element model).  Left: the sweep `reproduction.paper.scenes.coated_sweep()` (asks
limit_points and stability, modes 1..11) drawn as every sweep is (`figures.sweep.draw_map`): the critical mode as
the colour of each point, the threshold λ_i as contours.  Right: the finite-element detection (the `fem` ask, the
coarse mesh unless `--mesh`/REPRODUCTION_MESH) of the sweep `coated_sweep(fem=True)` at μ^e/μ^d = 1: the mode and
λ_i where the tangent's eigenvalue of that mode changes sign, against the impedance threshold of the same points.
Both sweeps run on the local pool and keep their points in the figures' store.
"""

import sys

import numpy as np

from figures import markers
from figures.output import STORE, mesh_name, save_figure, write_scenes, write_table
from figures.sweep import draw_map
from reproduction import paper, run_sweep
from reproduction.paper.scenes import coated_sweep

NAME = "beyond_sweep_coated"
SIDE = "extension"


def sweeps(mesh: str = "coarse") -> tuple[dict, dict]:
    """(the impedance sweep's summary, the finite-element sweep's summary), computed or read from the store."""
    impedance = run_sweep(coated_sweep(), None, quiet=True, store=STORE.root)
    fem = run_sweep(coated_sweep(fem=True, mesh=mesh), None, quiet=True, store=STORE.root)
    return impedance, fem


def rows_of(impedance: dict, fem: dict, mesh: str) -> list[dict]:
    """The CSV rows: one per impedance point (series "impedance") and one per finite-element point (series "fem",
    with the impedance threshold of the same point beside it)."""
    key = f"stability.{SIDE}"
    rows = [{"series": "impedance", "te": r["geometry.te"], "mu_ratio": r["material.mu_ratio"],
             "m": r.get(f"{key}.m"), "lambda_i": r.get(f"{key}.lambda_i"), "V": r.get(f"{key}.V"),
             "snap_lambda_i": r.get("limit_points.maximum.lambda_i"), "snap_V": r.get("limit_points.maximum.V"),
             "reason": r.get("reason")} for r in impedance["rows"]]
    by_point = {(r["te"], r["mu_ratio"]): r for r in rows}
    for r in fem["rows"]:
        point = (r["geometry.te"], r["material.mu_ratio"])
        imp = by_point.get(point, {})
        rows.append({"series": f"fem {mesh}", "te": point[0], "mu_ratio": point[1], "m": r.get(f"fem.{SIDE}.m"),
                     "lambda_i": r.get(f"fem.{SIDE}.lambda_i"), "V": r.get(f"fem.{SIDE}.V"),
                     "impedance_m": imp.get("m"), "impedance_lambda_i": imp.get("lambda_i"),
                     "reason": r.get("reason")})
    return rows


def draw(impedance: dict, rows: list[dict], mesh: str) -> None:
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": (1.5, 1)})
    draw_map(left, impedance)
    left.set_xlabel("$t^e$")
    left.set_ylabel(r"$\mu^e/\mu^d$")
    left.set_title(r"impedance method: critical mode (colour), threshold $\lambda_i$ (contours)", fontsize=9)
    fe = [r for r in rows if r["series"].startswith("fem")]
    te = np.array([r["te"] for r in fe])
    left.plot(te, [r["mu_ratio"] for r in fe], "o", ls="none", mfc="none", mec="k", ms=14,
              label="finite-element column (right)")
    left.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3)
    value = lambda rs, key: np.array([np.nan if r.get(key) is None else r[key] for r in rs], float)
    right.plot(te, value(fe, "impedance_lambda_i"), "-o", color="0.4", mfc="none", ms=8,
               label="impedance threshold")
    for m in sorted({r["m"] for r in fe if r["m"] is not None}):
        pick = [r["m"] == m for r in fe]
        right.plot(te[pick], value(fe, "lambda_i")[pick], "s", ls="none", ms=6,
                   label=f"finite elements ({mesh} mesh): $m = {m}$")
    for r in fe:
        if r["lambda_i"] is not None and r["impedance_m"] is not None:
            right.annotate(f"m = {r['m']} ({r['impedance_m']})", (r["te"], r["lambda_i"]), fontsize=7,
                           textcoords="offset points", xytext=(6, -10))
    right.set_title(rf"finite-element detections, $\mu^e/\mu^d = {fe[0]['mu_ratio']:g}$" if fe else "", fontsize=9)
    right.legend(fontsize=7)
    markers.finish(right, xlabel="$t^e$", ylabel=r"threshold $\lambda_i$")
    fig.suptitle(rf"coated DE balloon of Fig. 7: $t^d = 0.9$, $\overline{{P}} = {paper.FIG7_PRESSURES[1]:g}$, "
                 "voltage control, grounded-interface reading", fontsize=10)
    fig.tight_layout()
    save_figure(fig, NAME)
    plt.close(fig)


def main(argv=None):
    mesh = mesh_name(argv)
    impedance, fem = sweeps(mesh)
    rows = rows_of(impedance, fem, mesh)
    draw(impedance, rows, mesh)
    write_table(NAME, rows, {
        "figure": "beyond the paper, made by a sweep: critical mode and threshold over t^e x mu^e/mu^d",
        "td": 0.9, "P": paper.FIG7_PRESSURES[1], "control": "V", "side": SIDE,
        "electrical": paper.READINGS[0], "modes": "1-11", "impedance sweep": impedance["fields"],
        "fem sweep": fem["fields"], "mesh": mesh,
        "lambda_i": "series impedance: the first root of modes 1..11 along the path; series fem: where the tangent's "
                    "eigenvalue of mode m changes sign (the fem ask's first bifurcation)",
        "a point": "reproduction.paper.scenes.coated_sweep(fem) with geometry.te and material.mu_ratio set"})
    write_scenes(NAME, paper.scenes(NAME, mesh))


if __name__ == "__main__":
    main(sys.argv[1:])
