"""Post-buckling at the authors' resolution: the cost before and after, per branch and per figure, and
the statements of Section 5.3 there.

1. Before: the code of commit BEFORE (`git archive` into a temporary folder outside the repository, run in a
   subprocess, as bench_trace does) follows the representative branches `BRANCHES` on the paper mesh, one after
   the other: seconds (the critical eigenvector apart), steps, seconds per step, factorisations, SLEPc solves.
2. After: Figs. 9-13 with REPRODUCTION_MESH=paper from an empty results store (`python -m figures fig09 ... fig13`
   in a subprocess with its own output folder and store, so nothing is read from earlier runs): the time of each
   figure and of all five, and per branch (the `cost` its CSV records) the same columns as before.
3. The finite-element claims of `reproduction.paper.claims` on the mesh "paper", read from that store, and the Fig. 9
   branch of t^e = 0.9, +delta A, to its first singular point, where the inner face creases: the state of the
   tangent there and the local state against the surface instabilities of a half-space
   (`fem.analysis.surface_instability`).

Writes figures/out/bench_postbuckling.csv.  `python -m benchmarks bench_postbuckling [--mesh paper|default|coarse]
[--no-before] [--keep DIR]` (DIR keeps the store of step 2, e.g. to read it again with --store DIR --no-before).
The machine's load is printed with the times (other jobs share the two cores).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from figures.output import write_table

#: The last commit before the faster continuation (continuation with SLEPc at every point, secant steps, one process).
BEFORE = "ca13e0e"
FIGURES = ("fig09", "fig10", "fig11", "fig12", "fig13")
#: (t^e, side, delta A, A_max): the branch the issue timed (t^e = 0.95), the necking branch and the longest one.
BRANCHES = ((0.95, "compression", 1e-5, 0.3), (1.0, "extension", 1e-5, 0.3), (0.9, "compression", -1e-5, 1.0))

BEFORE_SCRIPT = """
import json, sys, time
from reproduction.studies import postbuckling as pb
te, side, delta, A_max, mesh = float(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
case = pb.Case(te, side, mesh=mesh, A_max=A_max)
critical = pb.critical_mode(case)
vector = pb.critical_eigenvector(case, critical)
start = time.perf_counter()
result, problem = pb.imperfect_run(case, delta, critical=critical, mode=vector, quiet=True)
print(json.dumps({"seconds": time.perf_counter() - start, "steps": result.steps, "status": result.status,
                  "factorisations": problem.counts["factorisations"], "eigen": problem.counts["eigen"]}))
"""


def load() -> str:
    return "load %.1f" % os.getloadavg()[0]


def root() -> Path:
    return Path(__file__).resolve().parent.parent


def before(mesh: str) -> list[dict]:
    """The BRANCHES with the code of commit BEFORE (empty if git cannot give it)."""
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(root()), "archive", BEFORE, "reproduction"], capture_output=True)
        if archive.returncode != 0:
            print(f"  (the code before, commit {BEFORE}, is not in this clone's history: skipped)")
            return []
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        env = dict(os.environ, PYTHONPATH=tmp, OMP_NUM_THREADS="1")
        rows = []
        for te, side, delta, A_max in BRANCHES:
            print(f"  before: t^e={te:g} {side} dA={delta:+g} to A={A_max:g} ({load()})", flush=True)
            done = subprocess.run([sys.executable, "-c", BEFORE_SCRIPT, str(te), side, str(delta), str(A_max), mesh],
                                  capture_output=True, text=True, env=env, cwd=tmp)
            if done.returncode != 0:
                print(f"  (the code before failed: {done.stderr.strip().splitlines()[-1]})")
                continue
            out = json.loads(done.stdout.strip().splitlines()[-1])
            rows.append({"code": f"before ({BEFORE})", "branch": branch_name(te, side, delta), **out,
                         "s_per_step": out["seconds"] / max(out["steps"], 1)})
    return rows


def branch_name(te: float, side: str, delta: float) -> str:
    return f"te{te:g}-{side}-dA{delta:+g}"


def figures_after(mesh: str, out: Path) -> tuple[list[dict], list[dict]]:
    """Figs. 9-13 from an empty store in `out`: (rows per figure, rows per branch)."""
    env = dict(os.environ, REPRODUCTION_MESH=mesh, REPRODUCTION_FIGURES_OUT=str(out),
               REPRODUCTION_STORE=str(out / "store"))
    print(f"  after: {' '.join(FIGURES)} on the {mesh} mesh from an empty store ({load()})", flush=True)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "figures", *FIGURES], env=env, cwd=root(), check=True,
                   stdout=subprocess.DEVNULL)
    total = time.perf_counter() - start
    timings = json.loads((out / "timings.json").read_text())
    figures = [{"code": "after", "figure": name, "seconds": timings[name]} for name in FIGURES]
    figures.append({"code": "after", "figure": "figs 9-13", "seconds": total})
    return figures, branch_costs(out / "store")


def branch_costs(store: Path) -> list[dict]:
    """Per branch CSV of a store: steps and the cost it records."""
    rows = []
    for path in sorted((store / "branch").glob("*.csv")):
        params, count = {}, -1
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("# "):
                    key, _, value = line[2:].partition(" = ")
                    params[key] = json.loads(value)
                else:
                    count += 1
        cost, parts = params.get("cost"), params.get("parts", {})
        if cost is None or "delta_A" not in parts:
            continue
        te, side = parts["geometry"]["te"], parts["side"]
        rows.append({"code": "after", "branch": branch_name(te, side, parts["delta_A"]), "steps": count - 1,
                     "seconds": cost["seconds"], "s_per_step": cost["seconds"] / max(count - 1, 1),
                     "factorisations": cost["factorisations"], "eigen": cost["eigen"],
                     "status": params.get("status")})
    return rows


def claims_at(mesh: str, store: str) -> list[dict]:
    """The finite-element claims and the crease row, from the store (mostly hits)."""
    from reproduction.paper import claims
    from reproduction.store import Store

    context = claims.Context(Store(store), mesh)
    rows = []
    for claim in [c for c in claims.CLAIMS if c.finite_elements] + [None]:
        start = time.perf_counter()
        if claim is None:
            row = fig9_branch_end(context)
        else:
            out = claim.evaluate(context)
            row = {"claim": claim.key, "holds": out["status"] == claim.expected, "reproduced": out["reproduced_value"]}
        row.update(mesh=mesh, seconds=time.perf_counter() - start)
        rows.append(row)
        print(f"{row['claim']} ({mesh}, {row['seconds']:.0f} s): holds={row['holds']}: {row['reproduced']}", flush=True)
    return rows


def fig9_branch_end(context) -> dict:
    """The Fig. 9 branch of t^e = 0.9, +delta A (the equatorial protrusion): its first singular point, where the
    inner face creases on fine meshes, with the state of the tangent there and the local state against the
    surface instabilities of a half-space, and where the run ended."""
    from reproduction import paper
    from reproduction.fem.axisymmetric import analysis

    scene = paper.compression_branches(0.9, context.mesh)[0]
    run = context.branches(scene, "compression")[paper.DELTA_A]
    result = run.result
    last = result.branch[-1]
    text = f"{result.status}; {len(result.branch)} points, last A = {last.data['A']:.3f} at P̄ = {last.p:.4f}"
    singular = analysis.first_singular_point(result)
    if singular is None:
        return {"claim": "fig9 t^e=0.9 +δA branch", "holds": "", "reproduced": text + "; no singular point"}
    i = singular["index"]
    end = analysis.instability_report(run.problem, result.branch.state(i), result.branch[i].p)
    face = analysis.surface_instability(end, scene.material)
    text += (f"; first singular point ({singular['kind']}) at A = {abs(singular['A_signed']):.4f}, "
             f"P̄ = {singular['P']:.4f}: lowest eigenvalue {end['eigenvalue']:.2f}, its mode on the {end['surface']} "
             f"surface at Θ = {end['theta_deg']:.1f}°, carried by {100 * end['share']:.1f}% of its nodes "
             f"({'localised' if end['localised'] else 'global'}); smallest in-plane stretch {end['min_stretch']:.3f} "
             f"at R = {end['min_stretch_R']:.3f}, Θ = {end['min_stretch_theta_deg']:.1f}° "
             f"(hoop {end['hoop_there']:.3f}, "
             f"field {face['field']:.3f}); Biot's limit there {face['biot_limit']:.3f} (stretch/limit "
             f"{face['ratio']:.3f}), plane-strain equivalent {face['plane_strain_stretch']:.3f} against the crease "
             f"onset {face['crease_stretch']:.2f}")
    return {"claim": "fig9 t^e=0.9 +δA branch", "holds": "", "reproduced": text}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(prog="bench_postbuckling")
    parser.add_argument("--mesh", default="paper", choices=("coarse", "default", "paper"))
    parser.add_argument("--no-before", action="store_true", help="skip the code before")
    parser.add_argument("--keep", help="run the figures into this folder (kept) instead of a temporary one")
    parser.add_argument("--store", help="read the claims from this store, the figures not run again")
    args, _ = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
    rows = [] if args.no_before else before(args.mesh)
    if args.store:
        store = args.store
        costs = branch_costs(Path(store))
    else:
        out = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench_postbuckling-"))
        figures, costs = figures_after(args.mesh, out)
        rows += figures
        store = str(out / "store")
        for row in figures:
            print(f"  {row['figure']}: {row['seconds']:.0f} s", flush=True)
    rows += costs
    for row in [r for r in rows if "branch" in r]:
        print(f"  {row['code']:18s} {row['branch']:28s} {row['steps']:4d} steps {row['seconds']:7.1f} s "
              f"{row['s_per_step']:5.2f} s/step {row['factorisations']:5d} factorisations {row['eigen']:4d} SLEPc",
              flush=True)
    rows += claims_at(args.mesh, store)
    write_table("bench_postbuckling", rows, {"mesh": args.mesh, "case": "t^d = 0.9, mu^e/mu^d = 10, V = 0.3",
                                             "delta_A": 1e-5, "before": BEFORE, "load": load()})


if __name__ == "__main__":
    main()
