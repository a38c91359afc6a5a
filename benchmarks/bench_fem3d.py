"""The 3D shell model: costs per mesh level, strong and weak scaling on 1 and 2 ranks, the choice of
the mixed form, and the detection against the impedance method.

Writes figures/out/bench_fem3d_{cost,scaling,mixed,detect}.csv and prints the tables.
- cost: per mesh level (the DE monolayer t^e = 1 and the bilayer t^e = 0.9; V̄ = 0.3, P̄ = -0.03): DOFs, seconds
  per Newton iteration (assembly + MUMPS LDL^T factorisation + solve, one rank), the factorisation's flops,
  entries and memory (MUMPS INFOG(22): MB summed over the ranks) per DOF, and one eigen-solve (30 pairs);
- scaling: the same under `mpirun -n 1` and `-n 2` (strong: one mesh; weak: a mesh of twice the DOFs on two
  ranks), and the iterative solver (GMRES + field split with GAMG) on one rank;
- mixed: the eigenvalues of the degree-5 cluster at P̄ = -0.04 (t^e = 1) with the pure P2 displacement form and
  with the mixed P2/P1 form, per mesh level: why the 3D model is mixed;
- detect: the first crossing (m, multiplicity, P̄_c) of t^e = 0.9, 0.95, 1 on the coarse mesh (and t^e = 1 on the
  default mesh: the convergence) against the impedance thresholds.

`python -m benchmarks bench_fem3d [--quick]`: --quick runs the costs, scaling and the mixed check of the coarse
level only (no detection).  The worker `python -m benchmarks.bench_fem3d --worker LEVEL SOLVER` (run under
mpirun by the scaling table) prints one JSON line.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
import time

MU_RATIO, V, P_COST = 10.0, 0.3, -0.03
#: the weak-scaling mesh: about twice the DOFs of "coarse" (its surface triangles sqrt(2) smaller)
LEVELS = {"coarse": None, "coarse-x2": (0.2 / 2**0.5, 20.0), "default": None}


def _scene(te: float, mesh: str = "coarse", solver: str = "direct"):
    from reproduction.scene import FemSettings, Geometry, Loading, Material, Scene

    return Scene(Geometry(0.9, te), Material(mu_ratio=MU_RATIO), Loading(control="P", V=V, side="compression"),
                 asks=("fem",), fem=FemSettings(model="3d", mesh="coarse" if mesh not in ("default", "paper") else mesh,
                                                solver=solver))


def _density(level: str):
    from reproduction.fem.shell.mesh import Density3D

    spec = LEVELS.get(level)
    return level if spec is None else Density3D(*spec)


def cost(te: float, level: str, solver: str = "direct", pressure: bool = True) -> dict:
    """One Newton iteration's parts and one eigen-solve at V̄ = 0.3, P̄ = -0.03, on this communicator."""
    from mpi4py import MPI

    from reproduction import continuation
    from reproduction.fem.axisymmetric.problem import ramp
    from reproduction.fem.shell.problem import ShellProblem, model_for

    comm = MPI.COMM_WORLD
    start = time.perf_counter()
    model = model_for(_scene(te, level, solver), comm, _density(level), pressure=pressure)
    build = time.perf_counter() - start
    problem = ShellProblem(model, "P", solver=solver, nev=30)
    ramp(problem, "V", V)
    corr = continuation.newton(problem, problem.state(), P_COST, continuation.Settings())
    problem.load(corr.x, P_COST)
    # one full Newton iteration: assembly, a fresh factorisation (or the iterative solve), a solve
    problem.linear.stale = True
    comm.barrier()
    t0 = time.perf_counter()
    solve = problem.jacobian(corr.x, P_COST)
    solve([problem.residual(corr.x, P_COST)])
    comm.barrier()
    newton = time.perf_counter() - t0
    row = {"te": te, "level": level, "solver": solver, "pressure": pressure, "ranks": comm.size,
           "dofs": model.n_dofs, "build_s": build, "newton_iteration_s": newton,
           "krylov_iterations": problem.newton.ksp.getIterationNumber()}
    if solver == "direct":
        F = problem.newton.ksp.getPC().getFactorMatrix()
        row.update(factor_gflops=F.getMumpsRinfog(3) / 1e9, factor_entries=int(F.getMumpsInfog(29)),
                   mumps_mb=int(F.getMumpsInfog(22)), bytes_per_dof=F.getMumpsInfog(22) * 2**20 / model.n_dofs)
        t0 = time.perf_counter()
        spectrum = problem.spectrum(corr.x, P_COST)
        row["eigen_solve_s"] = time.perf_counter() - t0
        row["lowest_eigenvalue"] = float(spectrum.values[0])
    peak = comm.allreduce(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, op=MPI.SUM)  # kB
    row["peak_rss_mb"] = peak / 1024
    return row


def mixed_rows() -> list[dict]:
    """The degree-5 cluster at P̄ = -0.04 of the DE monolayer, pure displacement against mixed."""
    from reproduction import continuation
    from reproduction.fem.axisymmetric.problem import ramp
    from reproduction.fem.shell.mesh import Density3D
    from reproduction.fem.shell.problem import ShellProblem, model_for

    rows = []
    for size, layers in ((0.3, 10.0), (0.2, 10.0), (0.2, 20.0)):
        for pressure in (False, True):
            model = model_for(_scene(1.0), mesh=Density3D(size, layers), pressure=pressure)
            problem = ShellProblem(model, "P", nev=40)
            ramp(problem, "V", V)
            corr = continuation.newton(problem, problem.state(), -0.04, continuation.Settings())
            spectrum = problem.spectrum(corr.x, -0.04)
            five = [q.value for q in spectrum.pairs if q.degree == 5]
            rows.append({"size": size, "per_thickness": layers, "form": "mixed P2/P1" if pressure else "P2",
                         "dofs": model.n_dofs, "lambda_bar": model.mean_inner_stretch(),
                         "degree5_min": min(five) if five else None, "degree5_max": max(five) if five else None,
                         "degree5_count": len(five), "lowest": float(spectrum.values[0]),
                         "lowest_degree": int(spectrum.pairs[0].degree)})
            print(f"  mixed  size {size} layers/unit {layers:g} {rows[-1]['form']:12s} {model.n_dofs:6d} DOFs  "
                  f"degree-5 eigenvalues {rows[-1]['degree5_min']} .. {rows[-1]['degree5_max']} "
                  f"({len(five)})", flush=True)
    return rows


def detect_rows(cases) -> list[dict]:
    from reproduction import pipeline
    from reproduction.fem.shell import detect as detect3d

    rows = []
    for te, level in cases:
        scene = _scene(te, level)
        ref = pipeline.critical_of(scene.replace(asks=("stability",)), "compression")
        out = detect3d.detect(scene, "compression", log=lambda msg: None)
        first = out["first"]
        rows.append({"te": te, "level": level, "dofs": out["dofs"], "m": first["m"], "m_impedance": ref["m"],
                     "multiplicity": first["multiplicity"], "rank": first["rank"], "P_c": first["P"],
                     "P_impedance": ref["P"], "difference": (first["P"] - ref["P"]) / abs(ref["P"]),
                     "split": first["split"], "seconds": out["seconds"], "eigen_solves": out["eigen_solves"]})
        print(f"  detect t^e = {te} {level:8s} {out['dofs']:6d} DOFs  m = {first['m']} ({ref['m']})  "
              f"{first['multiplicity']} eigenvalues  P_c = {first['P']:.6f} ({ref['P']:.6f}, "
              f"{100 * rows[-1]['difference']:+.2f}%)  split {first['split']:.2%}  {out['seconds']:.0f} s", flush=True)
    return rows


def _worker_rows(level: str, solver: str, ranks: int, te: float = 1.0) -> dict | None:
    """`cost` of one level under mpirun -n ranks (None if mpirun is missing or the run fails)."""
    if shutil.which("mpirun") is None:
        return None
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    cmd = ["mpirun", "-n", str(ranks), sys.executable, "-m", "benchmarks.bench_fem3d", "--worker", level, solver,
           str(te)]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=3600)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if done.returncode != 0 or not lines:
        print(f"  scaling run {' '.join(cmd[3:])} failed: {done.stderr[-500:]}", flush=True)
        return None
    return json.loads(lines[-1])


def scaling_rows(levels) -> list[dict]:
    rows = []
    # strong scaling: each level on 1 and 2 ranks, both solvers; weak scaling: coarse on 1 rank against
    # coarse-x2 (twice the DOFs) on 2
    runs = ([(level, solver, n) for level in levels for solver in ("direct", "iterative") for n in (1, 2)]
            + [("coarse-x2", solver, 2) for solver in ("direct", "iterative")])
    for level, solver, n in runs:
        row = _worker_rows(level, solver, n)
        if row is None:
            continue
        rows.append(row)
        extra = (f"  factor {row.get('factor_gflops', 0):.1f} GF  {row.get('bytes_per_dof', 0):.0f} B/DOF  eigen "
                 f"{row.get('eigen_solve_s', 0):.1f} s" if solver == "direct" else
                 f"  {row['krylov_iterations']} Krylov iterations")
        print(f"  {level:9s} {solver:9s} {n} rank(s) {row['dofs']:7d} DOFs  Newton iteration "
              f"{row['newton_iteration_s']:.2f} s{extra}  peak RSS {row['peak_rss_mb']:.0f} MB", flush=True)
    return rows


def main(argv: list[str] | None = None) -> None:
    from figures.output import write_table

    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv
    levels = ["coarse"] if quick else ["coarse", "default"]
    scaling = scaling_rows(levels)
    cost_rows = [r for r in scaling if r["ranks"] == 1 and r["solver"] == "direct"]
    bilayer = cost(0.9, "coarse")
    print(f"  cost t^e = 0.9 coarse {bilayer['dofs']} DOFs  Newton iteration {bilayer['newton_iteration_s']:.2f} s  "
          f"{bilayer['bytes_per_dof']:.0f} B/DOF  eigen {bilayer['eigen_solve_s']:.1f} s", flush=True)
    write_table("bench_fem3d_cost", cost_rows + [bilayer], {"V": V, "P": P_COST, "mu_ratio": MU_RATIO})
    write_table("bench_fem3d_scaling", scaling, {"V": V, "P": P_COST, "mu_ratio": MU_RATIO})
    write_table("bench_fem3d_mixed", mixed_rows(), {"V": V, "P": -0.04, "te": 1.0})
    if not quick:
        write_table("bench_fem3d_detect",
                    detect_rows([(1.0, "coarse"), (0.95, "coarse"), (0.9, "coarse"), (1.0, "default")]),
                    {"V": V, "mu_ratio": MU_RATIO})


if __name__ == "__main__":
    if "--worker" in sys.argv:
        level, solver, te = sys.argv[sys.argv.index("--worker") + 1:][:3]
        from mpi4py import MPI

        row = cost(float(te), level, solver)
        if MPI.COMM_WORLD.rank == 0:
            print(json.dumps(row), flush=True)
    else:
        main()
