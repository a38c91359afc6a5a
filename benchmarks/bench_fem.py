"""The finite elements at the coarse, default and paper resolutions: cost, agreement, convergence.

Writes figures/out/bench_fem_{cost,detect,fundamental}.csv and prints the tables.
- cost: DOFs, seconds per Newton iteration, per arclength corrector iteration (the bordered system: one
  assembly, one MUMPS factorisation, two solves) and per eigen-solve (6 eigenpairs, shift-and-invert with
  MUMPS) at t^d = t^e = 0.9, mu^e/mu^d = 10, V̄ = 0.3, P̄ = -0.3;
- detect: P̄_c and m by the finite elements and SLEPc (`fem.detect`) for the four cases of the CI test, against
  the impedance method's threshold (relative difference), with the time of each detection;
- fundamental: lambda_i against the radially symmetric solution for K/mu = 1e2..1e4 at each resolution (the
  quasi-incompressible error ~ 1/K and the mesh error), at V̄ = 0.3, P̄ = -0.3.

`python -m benchmarks bench_fem [--quick]`: --quick skips the paper resolution.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from figures.output import write_table
from reproduction.physics import radial, stability
from reproduction.scene import Geometry, Material

MAT = Material(mu_ratio=10.0)
CASES = [(0.9, "compression"), (0.95, "compression"), (1.0, "compression"), (1.0, "extension")]


def _loaded(model, newton, V=0.3, P=-0.3):
    for v in np.linspace(0, V, 4)[1:]:
        model.set_loads(V=v)
        newton.solve()
    model.set_loads(P=P)
    newton.solve()


def cost_rows(meshes) -> list[dict]:
    from reproduction import continuation
    from reproduction.fem.axisymmetric.eigen import EigenSolver
    from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions
    from reproduction.fem.axisymmetric.problem import BalloonProblem
    from reproduction.fem.newton import NewtonSolver

    rows = []
    g = Geometry(0.9, 0.9)
    for mesh in meshes:
        t = time.perf_counter()
        model = BalloonModel(g, MAT, ModelOptions(mesh=mesh))
        build = time.perf_counter() - t
        newton = NewtonSolver(model)
        _loaded(model, newton)
        newton.timings.update(assemble=0.0, solve=0.0, iterations=0)
        for P in (-0.31, -0.32, -0.33):  # a few fixed-load solves, timed per iteration
            model.set_loads(P=P)
            newton.solve()
        per_newton = newton.seconds_per_iteration()
        # three arclength steps from there: seconds per corrector iteration (assembly, factorisation, two solves)
        problem = BalloonProblem(model, "P", newton=newton, track=0)
        s = continuation.Settings(ds=0.01, ds_max=0.01, direction=-1, max_steps=3)
        result = continuation.pseudo_arclength(problem, problem.state(), -0.33, s, quiet=True)
        per_corrector = problem.seconds["newton"] / max(1, problem.counts["factorisations"])
        eig = EigenSolver(model, nev=6)
        eig.solve()
        per_eigen = min(eig.solve().seconds for _ in range(3))
        rows.append({"mesh": mesh, "dofs": model.n_dofs, "cells": model.msh.topology.index_map(2).size_global,
                     "build_s": build, "newton_iteration_s": per_newton, "corrector_iteration_s": per_corrector,
                     "corrector_iterations_per_step": result.newton_iterations / max(1, result.steps),
                     "eigen_solve_s": per_eigen})
        print(f"  cost {mesh:8s} {model.n_dofs:6d} DOFs  Newton it {per_newton:.3f} s  corrector it "
              f"{per_corrector:.3f} s  eigen {per_eigen:.3f} s  (mesh+forms {build:.1f} s)", flush=True)
    return rows


def detect_rows(meshes) -> list[dict]:
    from reproduction.fem.axisymmetric.detect import detect
    from reproduction.scene import FemSettings, Loading, Scene

    rows = []
    for te, side in CASES:
        g = Geometry(0.9, te)
        path = stability.loading_path(g, MAT, "P", 0.3, side)
        ref = stability.first_reached(stability.critical_points(path, range(1, 16)), path)
        for mesh in meshes:
            scene = Scene(g, MAT, Loading(control="P", V=0.3, side=side), asks=("fem",), fem=FemSettings(mesh=mesh))
            out = detect(scene, side, log=lambda msg: None)
            b = out["first"] or {}
            row = {"te": te, "side": side, "mesh": mesh, "dofs": out["dofs"], "m_fem": b.get("m"),
                   "m_impedance": ref.m, "P_fem": b.get("P"), "P_impedance": ref.P,
                   "rel_diff": (b["P"] - ref.P) / abs(ref.P) if b else float("nan"),
                   "lambda_fem": b.get("lambda_i"), "lambda_impedance": ref.lambda_i,
                   "located_as": b.get("located_as"), "eigenvalue_gap": b.get("eigenvalue_gap"),
                   "folds": ";".join(f"{f['P']:.8f}@{f['lambda_i']:.6f}" for f in out["folds"]),
                   "seconds": out["seconds"], "newton_iteration_s": out["newton_seconds_per_iteration"],
                   "eigen_solve_s": out["eigen_seconds_per_solve"], "points": len(out["points"])}
            rows.append(row)
            print(f"  detect t^e={te} {side:11s} {mesh:8s} m {row['m_fem']} (imp. {ref.m})  P̄_c {row['P_fem']:.8f} "
                  f"(imp. {ref.P:.6f}, {100 * row['rel_diff']:+.3f}%, {row['located_as']})  {row['seconds']:.1f} s",
                  flush=True)
    return rows


def fundamental_rows(meshes) -> list[dict]:
    from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions
    from reproduction.fem.newton import NewtonSolver

    g = Geometry(0.9, 0.9)
    ref = radial.equilibria(-0.3, 0.3, g, MAT)[0]
    rows = []
    for mesh in meshes:
        for kappa in (1e2, 1e3, 1e4):
            model = BalloonModel(g, MAT, ModelOptions(mesh=mesh, kappa=kappa))
            newton = NewtonSolver(model)
            _loaded(model, newton)
            lo, hi = model.inner_stretches()
            rows.append({"mesh": mesh, "K": kappa, "dofs": model.n_dofs, "lambda_ref": ref,
                         "err_volume": model.mean_inner_stretch() - ref, "err_vertex_min": lo - ref,
                         "err_vertex_max": hi - ref})
            print(f"  fundamental {mesh:8s} K={kappa:.0e}  err(lambda_bar) {rows[-1]['err_volume']:+.3e}  "
                  f"vertices [{lo - ref:+.3e}, {hi - ref:+.3e}]", flush=True)
    return rows


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    try:
        import dolfinx  # noqa: F401
    except ImportError:
        print("bench_fem: dolfinx is not importable (Debian's python3-dolfinx); skipped")
        return
    meshes = ["coarse", "default"] + ([] if "--quick" in argv else ["paper"])
    params = {"td": 0.9, "mu_ratio": 10.0, "V": 0.3, "meshes": meshes}
    write_table("bench_fem_cost", cost_rows(meshes), params)
    write_table("bench_fem_fundamental", fundamental_rows(meshes), {**params, "P": -0.3, "te": 0.9})
    write_table("bench_fem_detect", detect_rows(meshes), params)


if __name__ == "__main__":
    main()
