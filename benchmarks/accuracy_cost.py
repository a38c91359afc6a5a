"""What accuracy costs in time: error against a converged reference, and wall time, per method and setting.

Writes figures/out/accuracy_cost.{csv,pdf,png}; the README summarises the table.  Sections:
- radial: Gauss-Legendre points per layer for P̄(λ_i) and for the snap-through limit point;

"""

from __future__ import annotations

import numpy as np

from benchmarks.timing import best_time
from figures.output import save_figure, write_table
from reproduction import radial
from reproduction.scene import Geometry, Material

RADIAL_CASES = {
    "thin elastic t^e=0.99": (Geometry(1.0, 0.99), Material(), 0.0),
    "thick elastic t^e=0.3": (Geometry(1.0, 0.3), Material(), 0.0),
    "bilayer t^d=0.9 t^e=0.9": (Geometry(0.9, 0.9), Material(mu_ratio=10.0), 0.3),
}


def radial_rows() -> list[dict]:
    rows = []
    for case, (g, mat, V) in RADIAL_CASES.items():
        lam = np.array([0.7, 1.3, 3.0])
        ref_P = radial.pressure(lam, V, g, mat, n=400)
        ref_snap = radial.pressure_limit_points(V, g, mat, n=400)[0].lambda_i
        for n in (2, 4, 8, 16, 32, 48, 64):
            err_P = float(np.max(np.abs(radial.pressure(lam, V, g, mat, n=n) - ref_P) / np.abs(ref_P)))
            err_snap = abs(radial.pressure_limit_points(V, g, mat, n=n)[0].lambda_i - ref_snap)
            rows.append({"method": "radial", "case": case, "setting": f"n={n}", "quantity": "P(lambda_i) rel.",
                         "error": err_P, "seconds": best_time(lambda: radial.pressure(lam, V, g, mat, n=n)) / 3})
            rows.append({"method": "radial", "case": case, "setting": f"n={n}", "quantity": "snap lambda_i",
                         "error": err_snap,
                         "seconds": best_time(lambda: radial.pressure_limit_points(V, g, mat, n=n), repeat=2)})
    return rows


def sections():
    yield radial_rows


def plot(rows: list[dict]):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = sorted({r["method"] for r in rows})
    fig, axes = plt.subplots(1, len(methods), figsize=(5 * len(methods), 4), squeeze=False)
    for ax, method in zip(axes[0], methods):
        for (case, quantity) in sorted({(r["case"], r["quantity"]) for r in rows if r["method"] == method}):
            sel = [r for r in rows if r["method"] == method and r["case"] == case and r["quantity"] == quantity]
            ax.loglog([r["seconds"] for r in sel], [max(r["error"], 1e-17) for r in sel], "o-", label=f"{case}: {quantity}")
        ax.set_xlabel("wall time per evaluation [s]")
        ax.set_ylabel("error against converged reference")
        ax.set_title(method)
        ax.legend(fontsize=6)
    return fig


def main() -> None:
    rows = [row for section in sections() for row in section()]
    write_table("accuracy_cost", rows, {"reference": "radial: n=400 Gauss points per layer"})
    save_figure(plot(rows), "accuracy_cost")
    for r in rows:
        print(f"{r['method']:8s} {r['case']:26s} {r['setting']:10s} {r['quantity']:18s} "
              f"error {r['error']:.2e}  {r['seconds'] * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
