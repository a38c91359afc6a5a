"""One results store: every expensive result kept under a key made from what it depends on and the code it ran.

An item is named `<root>/<kind>/<label>-<key>` where `kind` says what it is ("stability", "fem", "branch",
"analysis", ...), `label` is a readable summary of the scene (t^d, t^e, mu^e/mu^d, the fixed load, the side) and
`key` the first 16 hex digits of the SHA-256 of

* `parts`: the plain data the result depends on (the scene parts a computation reads, the settings it was
  given; never the name of the scene or what else it asks), and
* the code version: the SHA-256 of the sources of `reproduction` except its front-ends (command line, claims,
  reports, the registry of the paper's scenes), so that a changed solver recomputes and a changed plot does not.

A JSON item (`memo`) is one file holding the parts, the code version and the value; an array item (`array`) a
`.npy` file with a JSON sidecar holding its SHA-256; a folder item (`folder`) is given to a computation that
fills it itself (a continuation branch: CSV + states, resumed after an interruption).  Every file is written
atomically.  A damaged item (unreadable, truncated, or not matching its checksum) is recomputed with a
warning on stderr, never read silently.

`Store(None)` keeps nothing: every request computes.  `hits` and `misses` count what was read and what was
computed (the archive reports which claims computed something no figure had).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import sys
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from reproduction.errors import ConvergenceError
from reproduction.files import atomic_write

#: Parts of `reproduction` that present results and compute none: a change in them keeps the store valid.
FRONT_ENDS = ("cli", "paper", "pipeline/report.py", "__main__.py", "progress.py")
#: The parts that only the finite elements run, and of those the ones only the 3D model runs.
FEM_PARTS = ("fem", "studies")
FEM3D_PARTS = ("fem/shell", "studies/which_branch.py")
#: The kinds of item computed by the finite elements; every other kind is analytical.  Each is keyed on the code
#: it can run: the analytical kinds on the sources outside FEM_PARTS (so a change in the finite elements keeps
#: the impedance results), the axisymmetric finite-element kinds on those and FEM_PARTS without FEM3D_PARTS, the
#: 3D kinds on everything.
FEM_KINDS = {"fem", "branch", "mode", "crossing"}
FEM3D_KINDS = {"fem3d", "which-branch", "which-branch-path"}


def _under(relative: str, parts: tuple[str, ...]) -> bool:
    return any(relative == p or relative.startswith(p + "/") for p in parts)


@lru_cache(maxsize=None)
def code_version(scope: str = "analytic") -> str:
    """SHA-256 (16 hex digits) of the computing sources (all but FRONT_ENDS) that `scope` can run: "analytic"
    (outside FEM_PARTS), "fem" (and FEM_PARTS without FEM3D_PARTS), "fem3d" (everything)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for source in sorted(root.rglob("*.py")):
        relative = source.relative_to(root).as_posix()
        if _under(relative, FRONT_ENDS):
            continue
        if scope == "analytic" and _under(relative, FEM_PARTS) or scope == "fem" and _under(relative, FEM3D_PARTS):
            continue
        h.update(relative.encode())
        h.update(source.read_bytes())
    return h.hexdigest()[:16]


def scope_of(kind: str) -> str:
    return "fem3d" if kind in FEM3D_KINDS else "fem" if kind in FEM_KINDS else "analytic"


def plain(value: Any) -> Any:
    """JSON-ready data: tuples as lists, numpy scalars and arrays as Python values, NaN as None (not found; an
    answer says why beside it).  An infinite number stays one, so that writing it fails loudly."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        return None if math.isnan(x) else x
    return value


def key_of(parts: Mapping[str, Any], kind: str = "") -> str:
    text = json.dumps({"parts": plain(parts), "code": code_version(scope_of(kind))}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def label_of(scene, side: str | None = None) -> str:
    """A readable name for the items of a scene: `td0.9-te0.95-mu10-V0.3-P[-side]`."""
    g, m, ld = scene.geometry, scene.material, scene.loading
    fixed = f"V{ld.V:g}" if ld.control == "P" else f"P{ld.P:g}"
    text = f"td{g.td:g}-te{g.te:g}-mu{m.mu_ratio:g}-{fixed}-{ld.control}" + (f"-{side}" if side else "")
    return re.sub(r"[^A-Za-z0-9.+_-]", "_", text)


def _with(path: Path, extension: str) -> Path:
    """path + extension (not Path.with_suffix: labels hold dots, as in te0.95)."""
    return path.with_name(path.name + extension)


def _warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr, flush=True)


class Store:
    """The results under `root` (None: nothing is kept)."""

    def __init__(self, root: str | Path | None):
        self.root = None if root is None else Path(root)
        self.hits = 0
        self.misses = 0

    def __repr__(self) -> str:
        return f"Store({str(self.root)!r})"

    def written(self) -> int:
        """How many items are kept (JSON values and arrays), those that worker processes wrote included."""
        if self.root is None or not self.root.exists():
            return 0
        return sum(1 for f in self.root.rglob("*")
                   if f.name.endswith((".json", ".npy")) and not f.name.endswith(".npy.json"))

    def path(self, kind: str, parts: Mapping[str, Any], label: str = "") -> Path | None:
        """Where the item of `kind` keyed on `parts` lives (None for a store that keeps nothing)."""
        if self.root is None:
            return None
        name = f"{label}-{key_of(parts, kind)}" if label else key_of(parts, kind)
        return self.root / kind / name

    # --- JSON values --------------------------------------------------------------------------------
    def get(self, kind: str, parts: Mapping[str, Any], label: str = "") -> tuple[bool, Any]:
        """(True, value) if the item is stored and intact, else (False, None) (a damaged one with a warning)."""
        path = self.path(kind, parts, label)
        if path is None:
            return False, None
        file = _with(path, ".json")
        if not file.exists():
            return False, None
        try:
            item = json.loads(file.read_text(encoding="utf-8"))
            if item.get("parts") == plain(parts) and item.get("code") == code_version(scope_of(kind)):
                self.hits += 1
                return True, item["value"]
            _warn(f"{file}: saved for other parts or code; computing it again")
        except (OSError, ValueError, KeyError, AttributeError) as err:
            _warn(f"{file} is damaged ({type(err).__name__}); computing it again")
        return False, None

    def put(self, kind: str, parts: Mapping[str, Any], value: Any, label: str = "") -> Any:
        """Store a computed value (counted as a miss); returns it as plain data.  A non-finite number in it is
        refused: a result is finite, or None with a reason beside it."""
        self.misses += 1
        value = plain(value)
        try:
            text = json.dumps({"kind": kind, "parts": plain(parts), "code": code_version(scope_of(kind)),
                               "value": value}, allow_nan=False)
        except ValueError:
            raise ConvergenceError(f"{kind} {label}: the result holds an infinite number") from None
        path = self.path(kind, parts, label)
        if path is not None:
            atomic_write(_with(path, ".json"), lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
        return value

    def memo(self, kind: str, parts: Mapping[str, Any], compute: Callable[[], Any], label: str = "") -> Any:
        """The stored value of `compute()` for these parts, computed (and stored) if missing or damaged."""
        found, value = self.get(kind, parts, label)
        return value if found else self.put(kind, parts, compute(), label)

    # --- arrays ---------------------------------------------------------------------------------------
    def array(self, kind: str, parts: Mapping[str, Any], compute: Callable[[], np.ndarray],
              label: str = "") -> np.ndarray:
        """The stored array of `compute()` (a .npy file checked against the SHA-256 in its sidecar)."""
        path = self.path(kind, parts, label)
        if path is not None:
            data, side = _with(path, ".npy"), _with(path, ".npy.json")
            if data.exists() and side.exists():
                try:
                    expected = json.loads(side.read_text(encoding="utf-8"))["sha256"]
                    raw = data.read_bytes()
                    if hashlib.sha256(raw).hexdigest() == expected:
                        self.hits += 1
                        return np.load(data)
                    _warn(f"{data} does not match its checksum; computing it again")
                except (OSError, ValueError, KeyError) as err:
                    _warn(f"{data} is damaged ({type(err).__name__}); computing it again")
        self.misses += 1
        value = np.asarray(compute())
        if path is not None:
            def write(tmp: str) -> None:
                with open(tmp, "wb") as f:
                    np.save(f, value)
            atomic_write(_with(path, ".npy"), write)
            digest = hashlib.sha256(_with(path, ".npy").read_bytes()).hexdigest()
            meta = json.dumps({"kind": kind, "parts": plain(parts), "code": code_version(scope_of(kind)),
                               "sha256": digest})
            atomic_write(_with(path, ".npy.json"), lambda tmp: Path(tmp).write_text(meta, encoding="utf-8"))
        return value

    # --- folders --------------------------------------------------------------------------------------
    def folder(self, kind: str, parts: Mapping[str, Any], label: str = "") -> Path | None:
        """The stem of a folder item that a computation fills and resumes itself (None: keep nothing)."""
        path = self.path(kind, parts, label)
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
        return path


def default_store() -> Store:
    """The store named by REPRODUCTION_STORE, else none (a library call keeps nothing unless told)."""
    root = os.environ.get("REPRODUCTION_STORE")
    return Store(root or None)
