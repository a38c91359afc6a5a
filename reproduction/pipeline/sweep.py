"""A sweep: every point of a scene's `[sweep]` table run through the pipeline, one row of headline numbers each.

`run_sweep(data, out)` validates every point first (`points`), reads the points already in
the store (kind "sweep-point", keyed on the point's scene without its name: a second run computes only what is
missing), sends the others to an executor (`executors.executor`: the local pool, or Dask with `scheduler`) and
writes `<out>/sweep.csv` and `<out>/sweep.json`: one row per point, the swept values and the headline numbers of
each ask (`headline`).  A point that fails (an InputError or a ConvergenceError: a load beyond the balloon, no
convergence) is a row with its `reason`, kept in the store as such; a point whose worker raised something else is
a row with its `reason` and not kept (the rerun tries it again).  Progress lines (done / running / failed, ETA) go
to stderr unless quiet; the Dask dashboard's address is printed when there is one.
"""

from __future__ import annotations

import io
import json
import sys
from pathlib import Path
from typing import Any, Mapping

from reproduction import files, pipeline
from reproduction.errors import ConvergenceError, InputError
from reproduction.pipeline import executors
from reproduction.progress import Progress
from reproduction.scene import Scene, formats
from reproduction.scene import sweep as scene_sweep
from reproduction.store import Store, label_of, plain

__all__ = ["KIND", "points", "point_parts", "headline", "sweep_point", "run_sweep", "row_columns", "write_rows"]

#: The store kind of a point's full answer.
KIND = "sweep-point"
LOADS = ("lambda_i", "P", "V")


def points(data: Mapping[str, Any]) -> tuple[scene_sweep.Sweep, list[tuple[dict[str, Any], Scene]]]:
    """The sweep of a scene's plain data and every point ({name: value}, Scene), each scene validated (a point
    that is not a valid scene is refused in one line naming its values).  Raises InputError."""
    if not isinstance(data, Mapping):
        raise InputError(f"a scene is a table of sections, got {type(data).__name__}")
    sweep = scene_sweep.sweep_of(data.get("sweep"))
    out = []
    for values in sweep.values():
        try:
            scene = Scene.from_dict(scene_sweep.with_values(data, values))
        except InputError as err:
            at = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise InputError(f"[sweep] the point {at}: {err}") from None
        out.append((values, scene))
    return sweep, out


def point_parts(scene: Scene) -> dict:
    """What a point's answer is keyed on: its scene as data, without its name."""
    return {k: v for k, v in scene.to_dict().items() if k != "name"}


def _state(prefix: str, state: Mapping | None, keys=LOADS) -> dict:
    return {f"{prefix}.{k}": (None if state is None else state.get(k)) for k in keys}


def _reasons(answer: Any, where: str = "") -> list[str]:
    """Every `reason` in an answer, with where it was found."""
    if isinstance(answer, Mapping):
        out = [f"{where}: {answer['reason']}" if where else str(answer["reason"])] if "reason" in answer else []
        for k, v in answer.items():
            if isinstance(v, Mapping):
                out += _reasons(v, f"{where}.{k}" if where else k)
        return out
    return []


def headline(answers: Mapping[str, Any]) -> dict:
    """The headline numbers of a point's answers: per ask the critical mode, λ_i, P̄, V̄, the limit points and the
    failure type; `notes` joins the reasons the answers give for what they do not hold (no mode bifurcates, no
    snap target), `reason` is why a point failed (None for one that did not)."""
    row: dict[str, Any] = {}
    if "error" in answers:
        return {"reason": answers["error"]}
    if "fundamental" in answers:
        a = answers["fundamental"]
        solutions = a.get("solutions")
        row["fundamental.solutions"] = None if solutions is None else len(solutions)
        row.update(_state("fundamental", solutions[0] if solutions else (None if solutions is not None else a)))
    if "limit_points" in answers:
        points = answers["limit_points"]["limit_points"]
        row["limit_points.count"] = len(points)
        first = next((p for p in points if p["kind"] == "maximum"), None)
        row.update(_state("limit_points.maximum", first))
    for ask in ("stability", "fem"):
        for side, a in answers.get(ask, {}).items():
            if not isinstance(a, Mapping):
                continue
            first = a.get("critical") if ask == "stability" else next(iter(a.get("bifurcations") or []), None)
            row.update(_state(f"{ask}.{side}", first, ("m", *LOADS)))
    for ask in ("fundamental", "limit_points", "stability"):
        a = answers.get(ask, {})
        sides = a.get("failure", {}) if ask != "stability" else {s: v.get("failure") for s, v in a.items()}
        for side, failure in sides.items():
            if isinstance(failure, Mapping):
                row[f"{ask}.{side}.failure"] = failure.get("type")
    reasons = _reasons({k: v for k, v in answers.items() if k != "physics"})
    row["notes"] = "; ".join(reasons) if reasons else None
    row["reason"] = None
    return row


def sweep_point(argument: tuple[dict, str | None]) -> tuple[dict, bool]:
    """One point (a worker's task): (its headline row, whether it was computed) from (the scene as data, the
    store's folder); its full answer kept in the store."""
    data, root = argument
    scene, store = Scene.from_dict(data), Store(root)
    parts, label = point_parts(scene), label_of(scene)
    found, answers = store.get(KIND, parts, label, expect=dict)
    if found:
        return headline(answers), False
    try:
        answers = pipeline.run(scene, store, quiet=True)
    except (InputError, ConvergenceError) as err:
        answers = {"error": str(err).splitlines()[0]}
    try:
        answers = store.put(KIND, parts, answers, label)
    except ConvergenceError as err:  # an infinite number: the row says so, nothing is kept
        return {"reason": str(err)}, True
    return headline(answers), True


def row_columns(names: tuple[str, ...], rows: list[dict]) -> list[str]:
    """The columns of a sweep's rows: the swept fields, every headline column in order of first appearance,
    `notes` and `reason` last."""
    return list(dict.fromkeys([*names, *(k for r in rows for k in r if k not in ("notes", "reason")), "notes",
                               "reason"]))


def write_rows(out: Path, names: tuple[str, ...], rows: list[dict], summary: dict) -> None:
    """`<out>/sweep.csv` (`files.write_csv`: the summary as `#` lines, the swept values, every headline column in
    order of first appearance, `notes` and `reason` last) and `<out>/sweep.json` (the summary and the rows, numbers
    in full), both written atomically."""
    columns = row_columns(names, rows)
    files.write_csv(out / "sweep.csv", [{c: r.get(c) for c in columns} for r in rows], summary)
    text = json.dumps(plain({**summary, "columns": columns, "rows": rows}), indent=1)
    files.atomic_write(out / "sweep.json", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


def run_sweep(data: Mapping[str, Any] | Path | str, out: Path | str | None, scheduler: str | None = None,
              workers: int = 2, quiet: bool = False, store: Path | str | None = None) -> dict:
    """Run every point of a scene's `[sweep]` table (the product of its fields' values) through the pipeline.

    Each point is the scene with those values; its answers are kept in the store (kind "sweep-point", keyed on the
    point's scene and the code version), so that a rerun computes only the points the store lacks.  A point that
    fails (a load beyond the balloon, no convergence) is a row with its `reason`; the others go on.

    Args:
        data: the scene with its `[sweep]` table ({"section.field": [values] or "a:b:n"}, docs/scenes.md): a
            scene file's path (.toml or JSON) or its plain data.
        out: the folder of `sweep.csv` and `sweep.json` (and of the store, `<out>/store`, unless `store`), or
            None: nothing written, nothing kept.
        scheduler: where the points run: None, the local process pool of `workers` processes; "local:N", a local
            Dask cluster of N workers; "tcp://HOST:PORT", a running Dask scheduler (`executors.executor`).
        workers: the local pool's processes (scheduler None).
        quiet: no progress lines on stderr.
        store: the store's folder, if not `<out>/store` (shared by every worker: on a cluster, a path all see).

    Returns:
        The summary, also written to `<out>/sweep.json`: `fields` ({name: values}), `points`, `computed`,
        `from_store`, `failed` (rows with a reason), `lost` (points whose worker failed), `scheduler`, `asks`,
        `columns` (`row_columns`) and `rows` (one per point, in the order of the product: the swept values and
        the headline numbers of each ask, `headline`).

    Raises:
        InputError: the `[sweep]` table or one of its points is not a valid scene, or the scheduler does not answer.
    """
    if isinstance(data, (str, Path)):
        data = formats.read(str(data))
    sweep, cases = points(data)
    root = (str(Path(store).resolve()) if store is not None else
            None if out is None else str(Path(out).resolve() / "store"))
    store = Store(root)
    rows: list[dict | None] = [None] * len(cases)
    todo, counts = [], {"computed": 0, "from_store": 0, "failed": 0}
    for k, (values, scene) in enumerate(cases):
        found, answers = store.get(KIND, point_parts(scene), label_of(scene), expect=dict)
        if found:
            rows[k] = {**values, **headline(answers)}
            counts["from_store"] += 1
        else:
            todo.append(k)
    stream = sys.stderr if not quiet else None
    if todo:
        with executors.executor(scheduler, workers) as ex:
            if ex.dashboard and not quiet:
                print(f"sweep: the Dask dashboard is at {ex.dashboard}", file=sys.stderr, flush=True)
            _compute(ex, cases, todo, root, rows, counts, stream)
    failed = sum(1 for r in rows if r and r.get("reason"))
    summary = {"fields": {name: list(values) for name, values in sweep.fields}, "points": len(cases),
               "computed": counts["computed"], "from_store": counts["from_store"], "failed": failed,
               "lost": counts["failed"], "scheduler": scheduler or "local pool", "asks": list(cases[0][1].asks)}
    if out is not None:
        write_rows(Path(out), sweep.names, rows, summary)
    if not quiet:
        print(f"sweep: {len(cases)} points, {counts['computed']} computed, {counts['from_store']} read from the "
              f"store, {failed} with a reason", file=sys.stderr, flush=True)
    return {**summary, "columns": row_columns(sweep.names, rows), "rows": rows}


def _compute(ex: executors.Executor, points: list, todo: list[int], root: str | None, rows: list,
             counts: dict, stream) -> None:
    """The points `todo` through the executor, their rows filled in as they finish, a progress line each."""
    items = [(points[k][1].to_dict(), root) for k in todo]
    with Progress(len(todo), "sweep", stream=stream or io.StringIO()) as bar:
        def finished(j: int, result: Any, error: str | None) -> None:
            k = todo[j]
            values = points[k][0]
            if error is not None:
                counts["failed"] += 1
                rows[k] = {**values, "reason": f"the worker failed: {error}"}
            else:
                row, computed = result
                counts["computed" if computed else "from_store"] += 1
                rows[k] = {**values, **row}
            done = bar.count + 1
            running = min(ex.workers, len(todo) - done)
            bar.step(f"done {done}, running {running}, failed {counts['failed']}")

        ex.map(sweep_point, items, finished)
