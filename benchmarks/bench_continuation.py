"""Cost of one pseudo-arclength step at the authors' mesh, against their ~4 s per step.

Case: t^d = t^e = 0.9, mu^e/mu^d = 10, V̄ = 0.3 (Fig. 9, blue), mesh "paper" (28 078 DOFs; the authors' 28 079
include their Real multiplier), K/mu = 1e3, the continuation's default Newton tolerance.  From the state at
P̄ = 0 (voltage ramp) a fixed number of secant-predictor steps of ds = 0.01 are taken along the fundamental
branch in compression, first without eigenvalue tracking (the authors' setting: BiFEniCS has none), then with
the two lowest eigenvalues tracked at every point (what the step control of the figures uses).

Reported per step: seconds, corrector iterations, factorisations; per corrector iteration: seconds (one
assembly of the tangent, one MUMPS factorisation, two solves, one residual); and the eigen-solve.  Writes
figures/out/bench_continuation.csv.  `python -m benchmarks bench_continuation [--mesh coarse|default|paper]
[--steps N]`; about 15-30 s on the paper mesh (measured 0.45-0.90 s per step untracked, 0.97-2.24 s tracked).
"""

from __future__ import annotations

import argparse
import sys
import time

from figures.output import write_table

AUTHORS_SECONDS_PER_STEP = 4.0  # legacy FEniCS 2019 + BiFEniCS on this machine


def measure(mesh: str, steps: int, track: int) -> dict:
    from reproduction import continuation
    from reproduction.fem.axisymmetric.problem import ramp
    from reproduction.paper import postbuckling_scene
    from reproduction.studies import postbuckling as pb

    scene = postbuckling_scene(0.9, mesh=mesh)
    t = time.perf_counter()
    problem = pb.problem_for(scene, "compression", track=track)
    setup = time.perf_counter() - t
    x0 = ramp(problem, "V", scene.loading.V)
    settings = pb.settings(scene, "compression", ds=0.01, ds_max=0.01, max_steps=steps)
    before = dict(problem.counts)
    t = time.perf_counter()
    result = continuation.pseudo_arclength(problem, x0, 0.0, settings, quiet=True)
    seconds = time.perf_counter() - t
    counts = {k: problem.counts[k] - before[k] for k in before}
    n_steps = result.steps
    iterations = result.newton_iterations
    # the first point (a converged Newton and a tangent) is part of the run: count it as a step's worth
    return {"mesh": mesh, "dofs": problem.model.n_dofs, "tracked_eigenvalues": track, "steps": n_steps,
            "setup_s": setup, "seconds": seconds, "s_per_step": seconds / n_steps,
            "corrector_iterations_per_step": iterations / n_steps,
            "factorisations_per_step": counts["factorisations"] / n_steps,
            "s_per_factorisation": seconds / max(1, counts["factorisations"]),
            "eigen_solves": counts["eigen"],
            "authors_s_per_step": AUTHORS_SECONDS_PER_STEP,
            "speedup_vs_authors": AUTHORS_SECONDS_PER_STEP / (seconds / n_steps)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="bench_continuation")
    parser.add_argument("--mesh", default="paper")
    parser.add_argument("--steps", type=int, default=6)
    args, _ = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
    rows = [measure(args.mesh, args.steps, track) for track in (0, 2)]
    for row in rows:
        print(f"{row['mesh']}: {row['dofs']} DOFs, eigenvalues tracked {row['tracked_eigenvalues']}: "
              f"{row['s_per_step']:.2f} s/step ({row['corrector_iterations_per_step']:.1f} corrector iterations, "
              f"{row['factorisations_per_step']:.1f} factorisations, {row['s_per_factorisation']:.2f} s each), "
              f"authors {AUTHORS_SECONDS_PER_STEP} s/step -> x{row['speedup_vs_authors']:.1f}", flush=True)
    write_table("bench_continuation", rows, {"case": "t^d = t^e = 0.9, mu^e/mu^d = 10, V = 0.3, compression",
                                             "ds": 0.01, "predictor": "secant"})


if __name__ == "__main__":
    main()
