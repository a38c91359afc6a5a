"""The statements of Section 5.3 at the paper's resolution (issue 6: coarse mesh in CI, the paper's in make bench).

The Section-5 claims of `reproduction.claims` (`SECTION5`: odd pitchforks, the transcritical even mode with
Koiter's fit of its limit points, its two shapes, necking of the monolayer only) evaluated on the mesh "paper"
(28 078 DOFs at t^e = 0.9, the authors' resolution), and the Fig. 9 branch of t^e = 0.9, +delta A followed to
A = 0.3, with the state of the tangent at its first singular point, where the inner face creases
(`fem.postbuckling.instability_report`).  That branch is saved where
`make figures` at the paper's resolution keeps it (figures/out/branches/), so either run reuses the other's.

Writes figures/out/bench_postbuckling.csv.  `python -m benchmarks bench_postbuckling [--mesh paper|default|coarse]`;
about 27 min on the paper mesh (measured with a second run on the 2 cores), 4 min on the coarse one.
"""

from __future__ import annotations

import argparse
import sys
import time

from figures.output import write_table


def fig9_branch_end(mesh: str) -> dict:
    """The Fig. 9 branch of t^e = 0.9, +delta A (the equatorial protrusion): its first singular point, where the
    inner face creases on fine meshes, with the state of the tangent there, and where the run ended."""
    from figures.postbuckling import branch_path, first_singular_point
    from reproduction.fem import postbuckling as pb

    case = pb.Case(te=0.9, mesh=mesh)
    result, problem = pb.imperfect_run(case, pb.DELTA_A, path=branch_path(case, pb.DELTA_A), quiet=True)
    last = result.branch[-1]
    text = f"{result.status}; {len(result.branch)} points, last A = {last.data['A']:.3f} at P̄ = {last.p:.4f}"
    singular = first_singular_point(result)
    if singular is None:
        return {"claim": "fig9 t^e=0.9 +δA branch", "holds": "", "reproduced": text + "; no singular point"}
    i = singular["index"]
    end = pb.instability_report(problem, result.branch.state(i), result.branch[i].p)
    text += (f"; first singular point ({singular['kind']}) at A = {abs(singular['A_signed']):.4f}, "
             f"P̄ = {singular['P']:.4f}: lowest eigenvalue {end['eigenvalue']:.2f}, its mode on the {end['surface']} "
             f"surface at Θ = {end['theta_deg']:.1f}°, carried by {100 * end['share']:.1f}% of its nodes "
             f"({'localised' if end['localised'] else 'global'}); smallest in-plane stretch {end['min_stretch']:.3f} "
             f"at R = {end['min_stretch_R']:.3f}, Θ = {end['min_stretch_theta_deg']:.1f}° (hoop {end['hoop_there']:.3f})")
    return {"claim": "fig9 t^e=0.9 +δA branch", "holds": "", "reproduced": text}


def main(argv=None) -> None:
    from reproduction import claims

    parser = argparse.ArgumentParser(prog="bench_postbuckling")
    parser.add_argument("--mesh", default="paper", choices=("coarse", "default", "paper"))
    args, _ = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
    statements = [(key, on_mesh) for key, *_, on_mesh in claims.SECTION5] + [("fig9 branch end", fig9_branch_end)]
    rows = []
    for name, compute in statements:
        start = time.perf_counter()
        out = compute(args.mesh)
        row = out if isinstance(out, dict) else {"claim": name, "holds": out.holds, "reproduced": out.reproduced}
        row.update(mesh=args.mesh, seconds=time.perf_counter() - start)
        rows.append(row)
        print(f"{row['claim']} ({args.mesh}, {row['seconds']:.0f} s): holds={row['holds']}: {row['reproduced']}",
              flush=True)
    write_table("bench_postbuckling", rows, {"mesh": args.mesh, "case": "t^d = 0.9, mu^e/mu^d = 10, V = 0.3",
                                             "delta_A": 1e-5})


if __name__ == "__main__":
    main()
