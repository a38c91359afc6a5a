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

Writes figures/out/bench_postbuckling.csv.

`--step`: the cost of one finite-element continuation step instead, side by side with the code of a git commit
(`--before REF`, default HEAD: its `reproduction` package from `git archive` in a temporary folder; or
`--before-tree DIR`, a folder holding that code): the branch of `STEP_BRANCH` (t^e = 0.95, m = 5, +delta A to
A = 0.3) followed by each code in its own process, the two alternating (`--pairs N` pairs, after one untimed run
each that fills their stores with the threshold and the critical mode). Per run: the CPU seconds of the
continuation alone (`time.process_time`, set-up excluded),
accepted and refused steps, Newton iterations per step, factorisations, block solves, inverse-subspace and SLEPc
eigen-solves, and where the time went (assembly, factorisation and solves; eigenvalues). Writes
docs/data/bench_postbuckling_step.csv: one row per run, the medians of each code and the ratios before/after.

`python -m benchmarks bench_postbuckling [--mesh paper|default|coarse] [--no-before] [--keep DIR]` (DIR keeps
the store of step 2, e.g. to read it again with --store DIR --no-before).
The machine's load is printed with the times (other jobs share the two cores).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import statistics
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


#: The branch of the step benchmark: (t^e, side, sign of delta A); the paper scene's delta A and A_max = 0.3.
STEP_BRANCH = (0.95, "compression", "+")
STEP_CSV = "docs/data/bench_postbuckling_step.csv"

STEP_SCRIPT = """
import importlib, json, statistics, sys, time
from reproduction import continuation
from reproduction.pipeline import critical_of
from reproduction.store import Store
from reproduction.studies import postbuckling as pb
scenes = importlib.import_module("reproduction.paper.scenes")
te, side, signs, mesh, store = float(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4], Store(sys.argv[5])
scene = scenes.postbuckling_scene(te, side, mesh=mesh, signs=signs)
critical = critical_of(scene, side, store)
vector = pb.critical_mode(scene, side, critical, store)
delta = scene.postbuckling.deltas[0]
problem = pb.problem_for(scene, side, critical, delta, vector, sign=delta)
x0 = pb._loaded(problem, scene.loading.V)
start = time.process_time()
result = continuation.pseudo_arclength(problem, x0, 0.0, pb.settings(scene, side), stop=pb.stop_rule(scene),
                                       quiet=True)
cpu = time.process_time() - start
newton = [pt.data["newton"] for pt in result.branch.points[1:]]
events = [[pt.data["event"], pt.p] for pt in result.branch.points if pt.data.get("event")]
print(json.dumps({"cpu_s": cpu, "steps": result.steps, "refused": result.rejected, "status": result.status,
                  "newton_per_step": sum(newton) / max(len(newton), 1), "newton_median": statistics.median(newton),
                  "newton_min": min(newton), "newton_max": max(newton), "A_end": result.branch[-1].data["A"],
                  "P_end": result.branch[-1].p, "events": events, **problem.counts,
                  **{f"{k}_s": v for k, v in problem.seconds.items()}}))
"""


def step_run(code: Path, mesh: str, store: Path) -> dict:
    """One run of STEP_SCRIPT with the code in `code` (its own process, one thread)."""
    te, side, signs = STEP_BRANCH
    env = dict(os.environ, PYTHONPATH=str(code), OMP_NUM_THREADS="1")
    done = subprocess.run([sys.executable, "-c", STEP_SCRIPT, str(te), side, signs, mesh, str(store)],
                          capture_output=True, text=True, env=env, cwd=str(code))
    if done.returncode != 0:
        raise RuntimeError(f"the step run with {code} failed: {done.stderr.strip().splitlines()[-1:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    out["cpu_per_step"] = out["cpu_s"] / max(out["steps"], 1)
    return out


def step_compare(mesh: str, ref: str, pairs: int, before_tree: Path | None = None) -> list[dict]:
    """The STEP_BRANCH with the code of git `ref` (or the folder `before_tree` holding the code before, `ref` then
    only its label) and with this tree, alternating, `pairs` timed pairs: one row per run, then the medians of
    each code and their ratios (before / after)."""
    tmp = Path(tempfile.mkdtemp(prefix="bench_step-"))
    if before_tree is None:
        before_tree = tmp / "before"
        before_tree.mkdir()
        archive = subprocess.run(["git", "-C", str(root()), "archive", ref, "reproduction"], capture_output=True,
                                 check=True)
        subprocess.run(["tar", "-x", "-C", str(before_tree)], input=archive.stdout, check=True)
    codes = {"before": before_tree, "after": root()}
    for i, code in enumerate(codes.values()):  # untimed: the threshold and the critical mode into each store
        step_run(code, mesh, tmp / f"store-{i}")
    rows = []
    for k in range(pairs):
        for i, (name, code) in enumerate(codes.items()):
            print(f"  step: pair {k + 1}/{pairs} {name} ({load()})", flush=True)
            rows.append({"code": name, "ref": ref if name == "before" else "working tree", "run": k + 1, "mesh": mesh,
                         "load": load(),
                         **step_run(code, mesh, tmp / f"store-{i}")})
    shutil.rmtree(tmp, ignore_errors=True)
    return rows + step_summary(rows, list(codes))


def step_summary(rows: list[dict], codes: list[str]) -> list[dict]:
    """The medians of each code, and the ratios before / after (pair by pair, then their median)."""
    keys = ("cpu_s", "cpu_per_step", "steps", "refused", "newton_per_step", "factorisations", "solves", "eigen",
            "ritz")
    median = lambda values: float(statistics.median(values))
    out = []
    for code in codes:
        mine = [r for r in rows if r["code"] == code]
        out.append({"code": code, "run": "median", **{k: median([r[k] for r in mine]) for k in keys}})
    before_rows, after_rows = ([r for r in rows if r["code"] == c] for c in codes)
    out.append({"code": "ratio before/after", "run": "median of pairs",
                **{k: median([b[k] / a[k] for b, a in zip(before_rows, after_rows) if a[k]]) for k in keys}})
    return out


def write_step_csv(rows: list[dict], path: Path) -> None:
    """The rows as CSV (the union of their columns, in order of appearance)."""
    columns = list(dict.fromkeys(k for r in rows for k in r))
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, columns)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (json.dumps(v) if isinstance(v, list) else v) for k, v in r.items()})


def read_step_csv(path: Path) -> list[dict]:
    """The rows of `write_step_csv` back, numbers as floats."""
    def value(v: str):
        try:
            return float(v)
        except ValueError:
            return v
    with open(path, encoding="utf-8") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def step_table(rows: list[dict]) -> list[str]:
    """The medians and ratios of `step_summary` as the lines of a Markdown table (docs/postbuckling.md)."""
    lines = ["| code | CPU to A = 0.3 (s) | CPU per step (s) | steps | refused | Newton iterations per step | "
             "factorisations | solves | SLEPc solves |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["run"] not in ("median", "median of pairs"):
            continue
        ratio = r["run"] != "median"
        f = (lambda v: f"{v:.2f}x") if ratio else (lambda v: f"{v:.4g}")
        lines.append(f"| {r['code']} | {f(r['cpu_s'])} | {f(r['cpu_per_step'])} | {f(r['steps'])} | "
                     f"{f(r['refused'])} | {f(r['newton_per_step'])} | {f(r['factorisations'])} | {f(r['solves'])} | "
                     f"{f(r['eigen'])} |")
    return lines


def print_step(rows: list[dict]) -> None:
    for r in rows:
        print(f"  {r['code']:22s} {str(r['run']):16s} CPU {r['cpu_s']:7.2f} s  {r['cpu_per_step']:6.3f} s/step  "
              f"{r['steps']:5.1f} steps  {r['refused']:4.1f} refused  {r['newton_per_step']:5.2f} Newton/step  "
              f"{r['factorisations']:6.1f} factorisations  {r['solves']:7.1f} solves  {r['eigen']:4.1f} SLEPc",
              flush=True)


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
    parser.add_argument("--step", action="store_true", help="the cost of a step against the code of --before")
    parser.add_argument("--before", default="HEAD", help="the git commit of the code before (--step)")
    parser.add_argument("--before-tree", help="a folder with the code before instead of --before's (--step)")
    parser.add_argument("--pairs", type=int, default=3, help="timed pairs of runs (--step)")
    args, _ = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
    if args.step:
        rows = step_compare(args.mesh, args.before, args.pairs, Path(args.before_tree) if args.before_tree else None)
        print_step(rows)
        write_step_csv(rows, root() / STEP_CSV)
        print(f"  wrote {STEP_CSV}; its table:", *step_table(rows), sep="\n", flush=True)
        return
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
