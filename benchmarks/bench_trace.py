"""Phase boundaries traced (reproduction.boundaries.trace) against the scanning code, side by side in one run.

* Fig. 4 sweep, 60 values of t^e in [0.3, 0.95], modes 1-11: the scanning code (commit BEFORE, run from a
  `git archive` of it in a subprocess, when git has it), today's scanning (`stability.marginal_sweep`: a fresh
  search at every t^e) and the trace (`trace.marginal` visiting the same 60 values), with the largest difference
  of the traced roots from the scanned ones and the mode switches located;
* Fig. 6 (DE monolayer, 18 values of t^d, V̄ = 0.1 and 0.3): the traces the figure draws
  (`reproduction.paper.traces("fig06")`: compression 1-11 with 12-60 searched at the checks, extension m = 1 with 2-11
  searched at the checks, the snap-through P̄_max(t^d)) against today's scanning of the same questions at the 18 values
  (compression over modes 1-11 and 12-60 beyond the threshold, extension m = 1 and 2-11 beyond it);
* Fig. 7 right (critical coating t^e_c against μ^e/μ^d, passive coating, P̄ = 0 and 0.06): the bisections of the
  code before (5 points per curve, t^e to 1e-4) against the traced curves the figure draws (continuous, t^e to
  rounding).

Times are wall and CPU seconds of this process (the subprocess's own for the code before); the machine's load is
printed with them (other jobs share the two cores).
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from reproduction import paper
from reproduction.boundaries import trace
from reproduction.physics import stability, thresholds
from reproduction.pipeline import boundary_asks
from reproduction.scene import PAPER_MODES, Geometry

#: The last commit before the tracing (the scanning code with batch-shared step counts).
BEFORE = "ca13e0e"
FIG4_TE = np.linspace(0.3, 0.95, 60)

BEFORE_FIG4 = """
import json, time
import numpy as np
from reproduction import stability
from reproduction.scene import Geometry, Material
paths = [stability.loading_path(Geometry(1.0, te), Material(), "P", 0.0, "compression")
         for te in np.linspace(0.3, 0.95, 60)]
wall, cpu = time.perf_counter(), time.process_time()
table, critical = stability.marginal_sweep(paths, range(1, 12))
print(json.dumps({"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu,
                  "table": np.where(np.isnan(table), -1.0, table).tolist()}))
"""

BEFORE_FIG7 = """
import json, time
from reproduction import thresholds
wall, cpu = time.perf_counter(), time.process_time()
out = {P: [thresholds.critical_coating(0.9, 10.0 ** x, P, "passive-coating") for x in (-1.0, -0.5, 0.0, 0.5, 1.0)]
       for P in (0.0, 0.06)}
print(json.dumps({"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu, "te_c": out}))
"""


def timed(function):
    wall, cpu = time.perf_counter(), time.process_time()
    result = function()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def load() -> str:
    return "load %.1f" % os.getloadavg()[0]


def before(script: str) -> dict | None:
    """Run `script` on the code of commit BEFORE (None, with a note, if git cannot give it)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", root, "archive", BEFORE, "reproduction"], capture_output=True)
        if archive.returncode != 0:
            print(f"  (the code before, commit {BEFORE}, is not in this clone's history: skipped)")
            return None
        subprocess.run(["tar", "-x", "-C", tmp], input=archive.stdout, check=True)
        env = dict(os.environ, PYTHONPATH=tmp)
        done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=tmp)
        if done.returncode != 0:
            print(f"  (the code before failed: {done.stderr.strip().splitlines()[-1]})")
            return None
        return json.loads(done.stdout.strip().splitlines()[-1])


def fig4() -> None:
    print(f"Fig. 4 sweep, 60 t^e x modes 1-11 ({load()}):")
    old = before(BEFORE_FIG4)
    if old is not None:
        print(f"  before (commit {BEFORE}):  {old['wall']:6.2f} s wall {old['cpu']:6.2f} s CPU")
    scene = paper.elastic_monolayer(0.3, asks=("stability",))
    paths = [stability.loading_path(Geometry(1.0, te), scene.material, "P", 0.0, "compression") for te in FIG4_TE]
    (table, _), wall, cpu = timed(lambda: stability.marginal_sweep(paths, PAPER_MODES))
    print(f"  scanning (today):        {wall:6.2f} s wall {cpu:6.2f} s CPU")
    out, wall, cpu = timed(lambda: trace.marginal(scene, "compression", "te", 0.3, 0.95, modes=PAPER_MODES,
                                                  beyond=(), at=FIG4_TE))
    print(f"  traced:                  {wall:6.2f} s wall {cpu:6.2f} s CPU  (goal < 2 s; {out['evaluations']} "
          f"states evaluated)")
    worst = 0.0
    for curve in out["curves"]:
        for p in curve["points"]:
            j = np.nonzero(FIG4_TE == p["te"])[0]
            if j.size:
                worst = max(worst, abs(p["lambda_i"] - table[j[0], curve["m"] - 1]))
    print(f"  traced - scanned, largest |Δλ_i| at the 60 t^e: {worst:.1e} (goal 1e-8)")
    if old is not None:
        t_old = np.where(np.array(old["table"]) < 0, np.nan, np.array(old["table"]))
        print(f"  today - before, largest |Δλ_i|: {np.nanmax(np.abs(table - t_old)):.1e} (the code before shared "
              "the step count of a batch, so its roots moved with the batch by up to this)")
    print("  switches: " + ", ".join(f"{s['from']}->{s['to']} at t^e = {s['te']:.8f}" for s in out["switches"]))


def fig6() -> None:

    print(f"Fig. 6, 18 t^d, V̄ = 0.1 and 0.3 ({load()}):")
    traced_by = {}
    for key, scene in paper.traces("fig06").items():
        traced_by[key], wall, cpu = timed(lambda: boundary_asks.trace_answer(scene))
        print(f"  traced {key[1]:11s} V̄ = {key[0]}: {wall:6.2f} s wall {cpu:6.2f} s CPU")
    total_scan = 0.0
    for V in paper.FIG6_VOLTAGES:
        scenes = [paper.de_monolayer(td, V) for td in paper.FIG6_TD]
        comp = [stability.loading_path(s.geometry, s.material, "P", V, "compression") for s in scenes]
        ext = [stability.loading_path(s.geometry, s.material, "P", V, "extension") for s in scenes]
        (c_scan, e_scan), wall, cpu = timed(lambda: (thresholds.thresholds(comp, PAPER_MODES, paper.MORE_MODES),
                                                     thresholds.thresholds(ext, (1,), PAPER_MODES[1:])))
        total_scan += cpu
        diff, agree = 0.0, True
        for side, found in (("compression", c_scan.in_modes), ("extension", e_scan.in_modes)):
            env = {e["td"]: e for e in traced_by[(V, side)]["envelope"]}
            for td, c in zip(paper.FIG6_TD, found):
                if c is not None and td in env:
                    diff = max(diff, abs(env[td]["lambda_i"] - c.lambda_i))
                    agree &= env[td]["m"] == c.m
        print(f"  scanning (today) V̄ = {V}: {wall:6.2f} s wall {cpu:6.2f} s CPU; traced - scanned thresholds at the "
              f"18 t^d: largest |Δλ_i| {diff:.1e}, same modes: {agree}")
    print(f"  CPU: scanning {total_scan:.1f} s (the figure before, 164 s wall on a quiet machine)")


def fig7() -> None:
    print(f"Fig. 7 right, t^e_c(μ^e/μ^d), P̄ = 0 and 0.06, passive coating ({load()}):")
    old = before(BEFORE_FIG7)
    if old is not None:
        print(f"  before (5 bisections per curve, t^e to 1e-4): {old['wall']:6.2f} s wall {old['cpu']:6.2f} s CPU")
    scenes = paper.traces("fig07").values()
    out, wall, cpu = timed(lambda: [boundary_asks.trace_answer(scene)["turn"] for scene in scenes])
    print(f"  traced curves:  {wall:6.2f} s wall {cpu:6.2f} s CPU ({sum(len(c['points']) for c in out)} points)")
    if old is not None:
        worst = max(abs(p["te"] - old["te_c"][str(P)][k])
                    for P, c in zip(paper.FIG7_PRESSURES, out)
                    for k, x in enumerate(paper.FIG7_LOG_MU)
                    for p in c["points"] if abs(np.log10(p["mu_ratio"]) - x) < 1e-12)
        print(f"  traced - before at the 5 points: {worst:.1e} (the bisections' own tolerance is 1e-4)")


def main() -> None:
    fig4()
    fig6()
    fig7()


if __name__ == "__main__":
    main()
