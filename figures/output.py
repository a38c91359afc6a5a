"""What every figure module shares: where output goes, atomic writes, CSV with parameters, parallel sweeps."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import pickle
from concurrent.futures import ProcessPoolExecutor
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np

import reproduction
from reproduction.files import atomic_write
from reproduction.progress import Progress

OUT = Path(os.environ.get("REPRODUCTION_FIGURES_OUT", Path(__file__).resolve().parent / "out"))


def write_table(name: str, rows: Iterable[Mapping[str, Any]], parameters: Mapping[str, Any]) -> Path:
    """figures/out/<name>.csv: `# key = value` parameter lines, then a header and the rows."""
    rows = list(rows)
    columns = list(dict.fromkeys(k for row in rows for k in row))

    def write(tmp: str) -> None:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            for key, value in parameters.items():
                f.write(f"# {key} = {json.dumps(value, default=str)}\n")
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            for row in rows:
                w.writerow({k: (f"{v:.12g}" if isinstance(v, (float, np.floating)) else v) for k, v in row.items()})

    return atomic_write(OUT / f"{name}.csv", write)


def save_figure(fig, name: str) -> list[Path]:
    """figures/out/<name>.pdf and .png (no creation date in the PDF, so reruns give the same bytes)."""
    metadata = {"pdf": {"CreationDate": None}, "png": {}}
    return [atomic_write(OUT / f"{name}.{ext}", lambda tmp, ext=ext: fig.savefig(tmp, format=ext, dpi=150,
                                                                         bbox_inches="tight",
                                                                         metadata=metadata[ext]))
            for ext in ("pdf", "png")]


def write_scenes(name: str, scenes: Iterable) -> Path:
    """figures/out/<name>.scenes.json: every scene the figure computed, so each number can be recomputed."""
    text = json.dumps([s.to_dict() for s in scenes], indent=1)
    return atomic_write(OUT / f"{name}.scenes.json", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))


@lru_cache(maxsize=1)
def code_version() -> str:
    """SHA-256 of the sources of `reproduction` and `figures`: saved sweep results are reused only by the code
    that computed them."""
    h = hashlib.sha256()
    for package in (Path(__file__).resolve().parent, Path(reproduction.__file__).resolve().parent):
        for source in sorted(package.rglob("*.py")):
            h.update(source.read_bytes())
    return h.hexdigest()[:16]


def _saved_result_path(label: str, function: Callable, item) -> Path:
    key = hashlib.sha256(repr((code_version(), function.__module__, function.__qualname__, item)).encode())
    return OUT / ".sweeps" / label.replace(" ", "_") / f"{key.hexdigest()[:24]}.pkl"


def _compute_and_save(args):
    function, item, path = args
    result = function(item)
    atomic_write(path, lambda tmp: Path(tmp).write_bytes(pickle.dumps(result)))
    return result


def sweep(function: Callable, items: list, label: str, workers: int | None = None) -> list:
    """map(function, items) over a process pool (both cores by default) with a progress line per item.

    Each result is saved (figures/out/.sweeps/) as soon as it is computed, keyed on the item and the source
    code, so an interrupted sweep resumes where it stopped and a changed code recomputes everything.
    With REPRODUCTION_MPI=1 the same sweep runs on an MPI pool (`mpirun -n N python -m mpi4py.futures -m
    figures`), for a user with a cluster.
    """
    paths = [_saved_result_path(label, function, item) for item in items]
    results = {k: pickle.loads(p.read_bytes()) for k, p in enumerate(paths) if p.exists()}
    todo = [k for k in range(len(items)) if k not in results]
    if todo and os.environ.get("REPRODUCTION_MPI") == "1":
        from mpi4py.futures import MPIPoolExecutor as Pool
        pool = Pool()
    else:
        pool = ProcessPoolExecutor(max_workers=workers or min(2, os.cpu_count() or 1))
    label = label + (f" ({len(results)} of {len(items)} resumed)" if results else "")
    with pool, Progress(len(todo), label) as bar:
        jobs = [(function, items[k], paths[k]) for k in todo]
        for k, result in zip(todo, pool.map(_compute_and_save, jobs)):
            results[k] = result
            bar.step(str(items[k]))
    return [results[k] for k in range(len(items))]
