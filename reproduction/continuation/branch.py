"""A branch of equilibria is data: a list of points saved as it grows.

Each point holds the continuation parameter, its scalar diagnostics (step size, Newton iterations, the
parameter component of the tangent, events such as folds and bifurcations) and the problem's observables
(for the balloon: P̄, V̄, the amplitude A of Section 5.3, lambda_i min/max, the inner volume, the energy, the
smallest eigenvalues).  The state vector of each point is kept beside the table, so that a run can restart
from its last points and a figure can draw any configuration without recomputation.

On disk a branch `<path>` is `<path>.csv` (the `# key = value` parameter lines of `figures.output`, a header,
one row per point) and `<path>.states/NNNNN.npy` (one array per point; under MPI one file per rank,
`NNNNN.rK.npy`, each holding that rank's owned entries).  Every file is written to a temporary name in the same
folder and renamed, so no reader ever sees a half-written file; a state is written before the table row that
refers to it.  Beside them the continuation keeps what its next step needs (`resume_state`): the tangent at the
last point (`<path>.states/tangent.npy`) and, in the parameters, the next step length and whether a crossing was
being bracketed; and why the run ended (the parameter "status").
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from reproduction.errors import InputError
from reproduction.files import atomic_write


@dataclass
class Point:
    """One equilibrium: the parameter p, the state x (None once it lives only on disk) and scalar data."""

    p: float
    x: np.ndarray | None
    data: dict[str, Any] = field(default_factory=dict)


def _format(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return "" if value is None else str(value)


def _parse(text: str) -> Any:
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class Branch:
    """Points in the order they were computed, optionally persisted under `path` (without extension).

    `parameters` are written as the table's `# key = value` lines (scene, settings, what the columns mean).
    `rank`/`size`: under MPI every rank stores its own part of each state; rank 0 alone writes the table.
    `keep_states`: "all" keeps every state on disk, "last" only the last two (enough to resume).
    """

    def __init__(self, path: str | Path | None = None, parameter: str = "p",
                 parameters: Mapping[str, Any] | None = None, rank: int = 0, size: int = 1,
                 keep_states: str = "all"):
        if keep_states not in ("all", "last"):
            raise InputError(f"keep_states = {keep_states!r}: expected 'all' or 'last'")
        self.path = None if path is None else Path(path)
        self.parameter = parameter
        self.parameters = dict(parameters or {})
        self.rank, self.size, self.keep_states = rank, size, keep_states
        self.points: list[Point] = []

    # --- files ---------------------------------------------------------------------------------------
    read_only = False  # a view of a saved branch (`head`): never written

    @property
    def csv_path(self) -> Path:
        return self.path.with_name(self.path.name + ".csv")

    @property
    def states_dir(self) -> Path:
        return self.path.with_name(self.path.name + ".states")

    def state_path(self, index: int) -> Path:
        suffix = "" if self.size == 1 else f".r{self.rank}"
        return self.states_dir / f"{index:05d}{suffix}.npy"

    @property
    def tangent_path(self) -> Path:
        return self.states_dir / ("tangent.npy" if self.size == 1 else f"tangent.r{self.rank}.npy")

    @staticmethod
    def _write_array(path: Path, x: np.ndarray) -> None:
        def write(tmp: str) -> None:
            with open(tmp, "wb") as f:
                np.save(f, np.asarray(x))

        atomic_write(path, write)

    def _write_state(self, index: int, x: np.ndarray) -> None:
        self._write_array(self.state_path(index), x)
        if self.keep_states == "last" and index >= 2 and self.state_path(index - 2).exists():
            self.state_path(index - 2).unlink()

    def save_table(self) -> None:
        """Rewrite the table (atomically) after the points' data changed in memory."""
        if self.rank != 0:
            return
        columns = ["index", self.parameter] + list(dict.fromkeys(k for pt in self.points for k in pt.data
                                                                 if k != self.parameter))

        def write(tmp: str) -> None:
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                for key, value in self.parameters.items():
                    f.write(f"# {key} = {json.dumps(value, default=str)}\n")
                w = csv.writer(f)
                w.writerow(columns)
                for i, pt in enumerate(self.points):
                    w.writerow([i, _format(pt.p)] + [_format(pt.data.get(k)) for k in columns[2:]])

        atomic_write(self.csv_path, write)

    # --- growing -------------------------------------------------------------------------------------
    def append(self, p: float, x: np.ndarray, data: Mapping[str, Any],
               resume: tuple[np.ndarray, float, bool] | None = None) -> Point:
        """Add a point and persist it (state first, then the table).  `resume`: (tangent x-part, next step
        length, bracketing) of the continuation at this point, kept so that a resumed run steps on the same."""
        if self.read_only:
            raise InputError(f"branch {self.path}: a view of a saved branch cannot grow")
        point = Point(float(p), np.array(x, copy=True), dict(data))
        index = len(self.points)
        self.points.append(point)
        if resume is not None:
            self._tangent = np.array(resume[0], copy=True)
            self.parameters["resume"] = {"point": index, "ds": float(resume[1]), "hold": bool(resume[2])}
        if self.path is not None:
            self._write_state(index, point.x)
            if resume is not None:
                self._write_array(self.tangent_path, self._tangent)
            self.save_table()
        return point

    def resume_state(self) -> tuple[np.ndarray, float, bool] | None:
        """(tangent x-part, next step length, bracketing) saved with the last point, or None if not kept."""
        info = self.parameters.get("resume")
        if not isinstance(info, dict) or info.get("point") != len(self.points) - 1:
            return None
        tangent = getattr(self, "_tangent", None)
        if tangent is None and self.path is not None and self.tangent_path.exists():
            tangent = np.load(self.tangent_path)
        if tangent is None:
            return None
        return tangent, float(info["ds"]), bool(info["hold"])

    def head(self, n: int) -> "Branch":
        """A read-only view of the first n points (states read from this branch's files)."""
        view = Branch(self.path, self.parameter, self.parameters, self.rank, self.size, self.keep_states)
        view.points = self.points[:n]
        view.read_only = True
        return view

    # --- reading -------------------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, i: int) -> Point:
        return self.points[i]

    def __iter__(self):
        return iter(self.points)

    def column(self, name: str) -> np.ndarray:
        """The values of one column as floats (NaN where a point has none)."""
        values = [pt.p if name == self.parameter or name == "p" else pt.data.get(name) for pt in self.points]
        return np.array([math.nan if v is None or isinstance(v, str) else float(v) for v in values])

    def state(self, i: int) -> np.ndarray:
        """The state of point i (from memory, else from disk)."""
        i = range(len(self.points))[i]
        if self.points[i].x is None:
            if self.path is None or not self.state_path(i).exists():
                raise InputError(f"branch {self.path}: the state of point {i} was not kept")
            try:
                self.points[i].x = np.load(self.state_path(i))
            except (OSError, ValueError, EOFError) as err:
                raise InputError(f"branch {self.path}: the state file {self.state_path(i).name} of point {i} is "
                                 f"damaged ({type(err).__name__}); delete the branch to compute it again") from None
        return self.points[i].x

    def events(self, kind: str | None = None) -> list[Point]:
        """Points flagged with an event ("fold", "bifurcation"), optionally of one kind."""
        return [pt for pt in self.points if pt.data.get("event") and (kind is None or pt.data["event"] == kind)]

    def rows(self) -> list[dict[str, Any]]:
        return [{"index": i, self.parameter: pt.p, **pt.data} for i, pt in enumerate(self.points)]

    @classmethod
    def load(cls, path: str | Path, rank: int = 0, size: int = 1, keep_states: str = "all") -> "Branch":
        """Read a saved branch (states are read lazily by `state`)."""
        branch = cls(path, rank=rank, size=size, keep_states=keep_states)
        if not branch.csv_path.exists():
            raise InputError(f"no saved branch at {branch.csv_path}")
        with open(branch.csv_path, encoding="utf-8") as f:
            lines = f.read().splitlines()
        header = [ln for ln in lines if ln.startswith("# ")]
        for ln in header:
            key, _, value = ln[2:].partition(" = ")
            branch.parameters[key] = json.loads(value)
        reader = csv.reader(lines[len(header):])
        columns = next(reader, None)
        if not columns or len(columns) < 2:
            raise InputError(f"branch {branch.csv_path} is damaged: no table header")
        branch.parameter = columns[1]
        for number, row in enumerate(reader):
            if len(row) != len(columns):
                raise InputError(f"branch {branch.csv_path} is damaged: row {number} has {len(row)} of "
                                 f"{len(columns)} columns")
            values = dict(zip(columns, row))
            data = {k: v for k, v in ((k, _parse(values[k])) for k in columns[2:]) if v is not None}
            branch.points.append(Point(float(values[columns[1]]), None, data))
        branch._check_states()
        return branch

    def _check_states(self) -> None:
        """The states the table refers to are on disk from the first kept one on (a branch that keeps only its last
        states has dropped a prefix) and of one length (per rank): a state file cut short or deleted in the middle
        is found here, not when a figure reads it."""
        present = [i for i in range(len(self.points)) if self.state_path(i).exists()]
        if not present:
            return
        missing = sorted(set(range(present[0], len(self.points))) - set(present))
        if missing:
            raise InputError(f"branch {self.csv_path} is damaged: the state of point {missing[0]} "
                             f"({self.state_path(missing[0]).name}) is missing")
        sizes = {}
        for i in present:
            sizes.setdefault(self.state_path(i).stat().st_size, []).append(self.state_path(i).name)
        if len(sizes) > 1:
            odd = min(sizes.values(), key=len)
            raise InputError(f"branch {self.csv_path} is damaged: state file(s) {', '.join(odd[:3])} differ in length "
                             "from the others (cut short?)")

    @classmethod
    def open(cls, path: str | Path | None, parameter: str = "p", parameters: Mapping[str, Any] | None = None,
             rank: int = 0, size: int = 1, keep_states: str = "all", resume: bool = True,
             match: tuple[str, ...] | None = None) -> "Branch":
        """The saved branch at `path` if there is one, `resume` is set and it was computed with the same
        `parameters` (those named in `match`, all by default; compared as JSON); else a new empty one (which
        overwrites it as it grows)."""
        parameters = dict(parameters or {})
        if path is not None and resume and Path(str(path) + ".csv").exists():
            branch = cls.load(path, rank, size, keep_states)
            same = json.loads(json.dumps(parameters, default=str))
            keys = same if match is None else [k for k in match if k in same]
            if all(branch.parameters.get(k) == same[k] for k in keys):
                branch.parameters.update(same)
                return branch
        return cls(path, parameter, parameters, rank, size, keep_states)
