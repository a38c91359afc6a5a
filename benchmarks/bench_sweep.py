"""Overhead of a sweep per analytical point: the hand loop over `reproduction.run`, the local pool and Dask.

Case: the coated DE balloon of Fig. 7 (t^d = 0.9, P̄ = 0.06, voltage control, extension, passive-coating reading)
with the asks `fundamental` and `limit_points` (radial solution only: the cheapest points, where an overhead shows
most), over t^e in [0.90, 0.99] x μ^e/μ^d in {3, 10}: `--points` points (default 40).  Every timing computes its
points cold (the physics' in-process caches emptied first, an empty store; the imports warm), the best of
`--repeat` runs:

* the hand loop a user writes (`reproduction.run` for each scene in one process), and the same loop over points
  already in the process's caches (what a loop repeated in one process measures: not a point's cost);
* `run_sweep` with `workers=1` (this process: the sweep's own validation, store and rows), on the local pool of 2;
* the executors alone, started and warmed (the workers' imports) before the clock starts: the local pool of 2 and
  (with `--dask`) Dask local:2, each with the workers' allocator tuned (`executors.tune_allocator`, the sweep's
  default) and as the workers start (Dask's nanny sets `MALLOC_TRIM_THRESHOLD_`), so the per-point overhead of Dask
  against the pool shows alone;
* (with `--dask`) `run_sweep` on a local Dask cluster of 2 workers, its start-up included; a started cluster's CPU
  while it waits and 200 empty tasks through it.

Every row has its wall and CPU seconds (`cpu_seconds`: a shared machine's load stretches the first much more than
the second).

Writes figures/out/bench_sweep.csv, and with `--dask` docs/data/sweep_overhead.csv.
`python -m benchmarks bench_sweep [--points N] [--repeat R] [--dask]`.

`--costs [--paper] [--shell]`: the cost of one point of each kind instead (`cost_scenes`: the analytical asks, the
finite-element detection on the coarse mesh, the paper's, the 3D shell's) and from them the wall time of Fig. 7's
phase diagrams at finite-element level on 64 and 512 cores (`phase_model`), into docs/data/sweep_costs.csv.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from figures.output import write_table
from reproduction.pipeline import executors
from reproduction.pipeline.sweep import points, run_sweep, sweep_point
from reproduction.store import Store, code_version

__all__ = ["scene_data", "forget", "cpu_seconds", "Clock", "hand_loop", "swept", "executor_only", "empty_task",
           "dask_machinery", "overheads",
           "cost_scenes", "costs", "phase_model", "main"]


def scene_data(points: int) -> dict:
    half = max(1, points // 2)
    return {"name": "bench sweep", "asks": ["fundamental", "limit_points"],
            "geometry": {"td": 0.9, "te": 0.95}, "material": {"mu_ratio": 10.0},
            "loading": {"control": "V", "P": 0.06, "side": "extension"},
            "stability": {"electrical": "passive-coating"},
            "sweep": {"geometry.te": f"0.90:0.99:{half}", "material.mu_ratio": [3.0, 10.0]}}


def forget() -> int:
    """Empty the in-process caches of the physics (functools caches of `reproduction` modules; the code version
    stays, one per process), so that a timing computes its points; returns how many were emptied."""
    emptied = 0
    for name, module in list(sys.modules.items()):
        if not name.startswith("reproduction.") or name == "reproduction.store":
            continue
        for value in list(vars(module).values()):
            if hasattr(value, "cache_clear") and getattr(value, "__module__", None) == name:
                value.cache_clear()
                emptied += 1
    return emptied


def cpu_seconds() -> float:
    """CPU seconds of this process and of every process it started, alive or ended (a shared machine's load
    stretches the wall time of a run, much less its CPU time)."""
    import psutil

    own = psutil.Process()
    return sum(sum(p.cpu_times()[:4]) for p in [own, *own.children(recursive=True)] if p.is_running())


class Clock:
    """Wall and CPU seconds (`cpu_seconds`) since it was made or last `lap`."""

    def __init__(self):
        self.wall, self.cpu = time.perf_counter(), cpu_seconds()

    def lap(self) -> tuple[float, float]:
        wall, cpu = time.perf_counter(), cpu_seconds()
        out = (wall - self.wall, cpu - self.cpu)
        self.wall, self.cpu = wall, cpu
        return out


def hand_loop(data: dict, cold: bool = True) -> tuple[float, float]:
    """(wall, CPU) seconds of `reproduction.run` over every point's scene, built by hand, into an empty store
    (`cold`: the caches emptied first)."""
    import reproduction

    scenes = [scene for _, scene in points(data)[1]]
    with tempfile.TemporaryDirectory() as folder:
        store = Store(Path(folder) / "store")
        if cold:
            forget()
        clock = Clock()
        for scene in scenes:
            try:
                reproduction.run(scene, store, quiet=True)
            except reproduction.InputError:
                pass
        return clock.lap()


def swept(data: dict, scheduler: str | None, workers: int) -> tuple[float, float]:
    """(wall, CPU) seconds of `run_sweep` into an empty folder, the caches emptied first."""
    with tempfile.TemporaryDirectory() as folder:
        forget()
        clock = Clock()
        summary = run_sweep(data, Path(folder), scheduler=scheduler, workers=workers, quiet=True)
        if summary["computed"] != len(summary["rows"]):
            raise RuntimeError(f"bench_sweep: {summary['computed']} of {len(summary['rows'])} points computed")
        return clock.lap()


def executor_only(data: dict, scheduler: str | None, tune: bool) -> tuple[tuple[float, float], tuple[float, float]]:
    """((wall, CPU) seconds to start and warm the executor, (wall, CPU) seconds of its `map` of `sweep_point` over
    the points) for 2 workers; a Dask cluster's workers import the project (`code_version`) before the clock."""
    items = [scene.to_dict() for _, scene in points(data)[1]]
    with tempfile.TemporaryDirectory() as folder:
        forget()
        clock = Clock()
        with executors.executor(scheduler, 2, tune=tune) as ex:
            if isinstance(ex, executors.DaskExecutor):
                ex.client.run(code_version)
            ready = clock.lap()
            failed: list[str] = []
            ex.map(sweep_point, [(item, folder) for item in items],
                   lambda k, result, error: failed.append(error) if error else None)
            mapped = clock.lap()
        if failed:
            raise RuntimeError(f"bench_sweep: {len(failed)} points failed: {failed[0]}")
        return ready, mapped


def empty_task(item: Any) -> Any:
    """A task that does nothing: what Dask costs a point beyond its work."""
    return item


def dask_machinery(tasks: int = 200, idle: float = 10.0) -> tuple[float, tuple[float, float]]:
    """(the CPU share of one core a started local:2 cluster uses while it waits, (wall, CPU) seconds of `tasks`
    empty tasks through it)."""
    with executors.executor("local:2", 2) as ex:
        ex.client.run(code_version)
        clock = Clock()
        time.sleep(idle)
        share = clock.lap()[1] / idle
        ex.map(empty_task, list(range(tasks)), lambda k, result, error: None)
        return share, clock.lap()


def overheads(data: dict, dask: bool, repeat: int = 1) -> list[dict]:
    """The rows (how, points, seconds, cpu_seconds, per_point, cpu_per_point, ratio to the cold hand loop), each
    the best of `repeat` runs."""
    n = len(points(data)[1])
    hand_loop(data)  # warm: the imports, for every timing alike
    timings: list[tuple[str, list[tuple[float, float]], int]] = []  # (how, [(wall, CPU) of each run], points)

    def best(how: str, function) -> None:
        timings.append((how, [function() for _ in range(repeat)], n))

    best("hand loop over reproduction.run", lambda: hand_loop(data))
    best("hand loop, every point in the caches already", lambda: hand_loop(data, cold=False))
    best("sweep, workers=1 (this process)", lambda: swept(data, None, 1))
    best("sweep, local pool of 2", lambda: swept(data, None, 2))
    # the pool first: after a Dask client this process runs threads, and the pool starts fresh interpreters
    for how, scheduler in [("local pool of 2", None)] + ([("Dask local:2", "local:2")] if dask else []):
        for tune in (False, True):
            allocator = "allocator tuned" if tune else "allocator as the workers start"
            runs = [executor_only(data, scheduler, tune) for _ in range(repeat)]
            if scheduler is not None and tune:
                timings.append((f"{how} start-up and warm-up alone", [r[0] for r in runs], 0))
            timings.append((f"{how} map alone, {allocator}", [r[1] for r in runs], n))
    if dask:
        best("sweep, Dask local:2 (start-up included)", lambda: swept(data, "local:2", 2))
        idle, empty = dask_machinery()
        timings.append(("Dask local:2 waiting, per second (of CPU: ms a second)", [(1.0, idle)], 1))
        timings.append(("Dask local:2, 200 empty tasks", [empty], 200))
    base = min(wall for wall, _ in timings[0][1])
    rows = []
    for how, runs, count in timings:
        wall, cpu = min(r[0] for r in runs), min(r[1] for r in runs)
        rows.append({"how": how, "points": count, "seconds": wall, "cpu_seconds": cpu,
                     "per_point": wall / count if count else 0.0, "cpu_per_point": cpu / count if count else 0.0,
                     "ratio": wall / base})
    return rows


#: Where the cost model goes (docs/howto/sweep.md, "What a point costs").
COSTS = Path(__file__).resolve().parents[1] / "docs" / "data" / "sweep_costs.csv"
#: Where the overheads of `--dask` go (docs/howto/sweep.md, "What a point costs").
OVERHEAD = COSTS.parent / "sweep_overhead.csv"
#: Fig. 7's phase diagrams at finite-element level: t^e_c located in FIG7_TE_BRACKET to this width per point.
TE_TOLERANCE = 1e-4


def cost_scenes(paper_mesh: bool, shell: bool) -> list[tuple[str, str, Any]]:
    """(what, mesh, scene) of each point timed by `costs`: the analytical asks, the finite-element detection."""
    from reproduction.paper.scenes import coated_sweep
    from reproduction.scene import Scene
    from reproduction.scene import sweep as scene_sweep

    point = lambda data, **values: Scene.from_dict(scene_sweep.with_values(data, values))
    radial = {k: v for k, v in scene_data(2).items() if k != "sweep"}
    out = [("radial: fundamental, limit_points", "-", Scene.from_dict(radial)),
           ("stability, modes 1..11 (+ limit_points)", "-",
            point(coated_sweep(), **{"geometry.te": 0.95, "material.mu_ratio": 10.0})),
           ("design: the thinnest coating that suppresses necking", "-",
            Scene.load(str(COSTS.parents[2] / "examples" / "design_critical_coating.toml"))),
           ("fem detect (axisymmetric)", "coarse",
            point(coated_sweep(fem=True), **{"geometry.te": 0.95, "material.mu_ratio": 1.0}))]
    if paper_mesh:
        out.append(("fem detect (axisymmetric)", "paper",
                    point(coated_sweep(fem=True, mesh="paper"), **{"geometry.te": 0.95, "material.mu_ratio": 1.0})))
    if shell:
        out.append(("fem detect (3D shell)", "coarse", Scene.from_dict({
            "name": "3D DE monolayer", "asks": ["fem"], "geometry": {"td": 0.9, "te": 1.0},
            "material": {"mu_ratio": 10.0}, "loading": {"control": "P", "V": 0.3, "side": "compression"},
            "fem": {"model": "3d", "mesh": "coarse"}})))
    return out


def load() -> str:
    """The machine's load averages (1, 5, 15 minutes) and cores, as `uptime` says them."""
    import os

    return " ".join(f"{x:.1f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


def costs(paper_mesh: bool = False, shell: bool = False, overhead: float | None = None) -> list[dict]:
    """Seconds (wall, CPU) per point of each case of `cost_scenes`, computed cold into an empty store, and from
    them the wall time of Fig. 7's two phase diagrams at finite-element level on 64 and 512 cores (`phase_model`);
    `overhead`: the per-point overhead of the executor (seconds) added to each detection."""
    import reproduction

    rows = []
    for what, mesh, scene in cost_scenes(paper_mesh, shell):
        if mesh != "-":  # the finite-element stack's imports, once, outside the clock
            from reproduction.fem import detection  # noqa: F401
        with tempfile.TemporaryDirectory() as folder:
            forget()
            clock = Clock()
            reproduction.run(scene, Store(Path(folder) / "store"), quiet=True)
            wall, cpu = clock.lap()
        rows.append({"what": what, "mesh": mesh, "seconds": wall, "cpu_seconds": cpu, "load": load()})
        print(f"  {what:55s} {mesh:7s} {wall:8.2f} s wall {cpu:8.2f} s CPU  (load {rows[-1]['load']})", flush=True)
    fe = {r["mesh"]: r for r in rows if r["what"].startswith("fem detect (axi")}
    for mesh, row in fe.items():
        rows += phase_model(row["cpu_seconds"], mesh, overhead or 0.0)
    return rows


def phase_model(detection: float, mesh: str, overhead: float) -> list[dict]:
    """The wall time of Fig. 7's phase diagrams at finite-element level: each point of the traced t^e_c curves
    (as many as figures/fig07 draws: `paper.traces("fig07")`, read from the store or traced) is a search of t^e in
    `FIG7_TE_BRACKET` to `TE_TOLERANCE` by k-section (the cores c given to one point evaluate c values of t^e at once,
    ceil(log_{c+1}(width/tol)) rounds), every detection `detection` + `overhead` seconds, independent points on
    separate cores (perfect scaling)."""
    import math

    from figures.output import STORE
    from reproduction import paper, pipeline
    from reproduction.paper.scenes import FIG7_TE_BRACKET

    counts = [len(pipeline.run(scene, STORE, quiet=True)["trace"]["turn"]["points"])
              for scene in paper.traces("fig07").values()]
    points, width = sum(counts), FIG7_TE_BRACKET[1] - FIG7_TE_BRACKET[0]
    rows = []
    for cores in (64, 512):
        per_point = max(1, cores // points)
        rounds = math.ceil(math.log(width / TE_TOLERANCE) / math.log(per_point + 1))
        waves = math.ceil(points * per_point / cores)
        wall = waves * rounds * (detection + overhead)
        rows.append({"what": f"Fig. 7 phase diagrams at FE level on {cores} cores ({points} points, {per_point} "
                             f"cores each, {rounds} rounds)", "mesh": mesh, "seconds": wall, "cpu_seconds": None,
                     "load": "model"})
        print(f"  {rows[-1]['what']:90s} {mesh:7s} {wall:9.0f} s", flush=True)
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="bench_sweep")
    parser.add_argument("--points", type=int, default=40)
    parser.add_argument("--repeat", type=int, default=1, help="the best of R runs per timing")
    parser.add_argument("--dask", action="store_true", help="also time a local Dask cluster of 2 workers")
    parser.add_argument("--costs", action="store_true", help=f"the cost of a point of each kind, into {COSTS.name}")
    parser.add_argument("--paper", action="store_true", help="with --costs: the paper mesh's detection too")
    parser.add_argument("--shell", action="store_true", help="with --costs: the 3D shell's detection too")
    parser.add_argument("--overhead", type=float, default=0.05,
                        help="with --costs: the executor's overhead per point, seconds (the Dask rows of --dask)")
    args = parser.parse_args(sys.argv[2:] if argv is None and sys.argv[1:2] == ["bench_sweep"] else argv or [])
    if args.costs:
        from reproduction.files import write_csv

        rows = costs(args.paper, args.shell, args.overhead)
        write_csv(COSTS, rows, {"command": "python -m benchmarks bench_sweep --costs" + " --paper" * args.paper
                                + " --shell" * args.shell, "machine": "the project's 2-core machine, Debian 12",
                                "cpu_seconds": "of this process and every process it started",
                                "overhead": args.overhead,
                                "model": " ".join(phase_model.__doc__.split("\n\n")[0].split())})
        return
    data = scene_data(args.points)
    rows = overheads(data, args.dask, max(1, args.repeat))
    for row in rows:
        print(f"{row['how']:58s} {row['points']:3d} points {row['seconds']:7.2f} s {row['per_point'] * 1e3:7.1f} "
              f"ms/point  CPU {row['cpu_per_point'] * 1e3:7.1f} ms/point  x{row['ratio']:.2f}")
    parameters = {"points": rows[0]["points"], "asks": data["asks"], "sweep": data["sweep"], "repeat": args.repeat,
                  "command": "python -m benchmarks bench_sweep" + f" --points {args.points}" + " --dask" * args.dask,
                  "machine": "the project's 2-core machine, Debian 12", "load": load(),
                  "cpu": "CPU seconds of this process and every process it started"}
    write_table("bench_sweep", rows, parameters)
    if args.dask:
        from reproduction.files import write_csv

        write_csv(OVERHEAD, rows, parameters)


if __name__ == "__main__":
    main(sys.argv[1:])
