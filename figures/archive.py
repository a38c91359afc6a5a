"""`python -m figures.archive`: the paper-reproduction archive.

dist/reproduction-archive-<commit>.tar.gz holds every figure (PDF, PNG), its data (CSV) and its scenes
(JSON) from figures/out/, REPRODUCTION.md (one row per published number or claim, from
`reproduction.paper.claims`), claims.json, and manifest.json: the software versions, the commit, the date, the
machine, the run time of each figure, the SHA-256 of each file and the command that rebuilds the archive.
`python -m figures.archive --verify ARCHIVE` recomputes the hashes of an unpacked or packed archive.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import platform
import subprocess
import sys
import tarfile
import time
from pathlib import Path

from figures.output import OUT
from reproduction.files import atomic_write

ROOT = Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"


def _version(module: str) -> str:
    try:
        mod = __import__(module)
    except ImportError:
        return "not installed"
    if module == "petsc4py":
        from petsc4py import PETSc
        return ".".join(map(str, PETSc.Sys.getVersion()))
    if module == "slepc4py":
        from slepc4py import SLEPc
        return ".".join(map(str, SLEPc.Sys.getVersion()))
    return getattr(mod, "__version__", "unknown")


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return out.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def reproduction_markdown(rows: list[dict], commit: str, mesh: str) -> str:
    from reproduction.paper.claims import claims_table

    counts = {s: sum(r["status"] == s for r in rows) for s in ("reproduced", "differs")}
    computed = [r for r in rows if r["computed"]]
    text = (f"# Reproduction record\n\nCommit {commit}; finite elements on the {mesh} mesh. {counts['reproduced']} "
            f"statements reproduced, {counts['differs']} differ (each with what the project finds instead, checked "
            "within its own tolerance; docs/reproduction.md has the evidence).\n\n" + claims_table(rows))
    text += ("\n## What the claims computed beyond the figures\n\nEvery claim reads the results the figures stored "
             "(`figures/out/store/`); these computed something no figure makes, for the reason given:\n\n")
    text += "".join(f"- `{r['key']}`: {r['computed']} result(s); {r['computes'] or 'no reason declared'}\n"
                    for r in computed) or "- none\n"
    return text


def build() -> Path:
    from figures.output import STORE, mesh_name
    from reproduction.paper.claims import CLAIMS, Context, evaluate
    from reproduction.progress import Progress

    commit = _commit()
    files = sorted(p for p in OUT.glob("*") if p.is_file() and not p.name.startswith("."))
    if not any(p.suffix == ".csv" for p in files):
        raise SystemExit("error: figures/out/ has no figure data: run `make figures` first")
    start = time.perf_counter()
    mesh = mesh_name([])
    with Progress(len(CLAIMS), "archive claims") as bar:
        rows = evaluate(context=Context(STORE, mesh), progress=bar.step)
    members = {f"figures/{p.name}": p.read_bytes() for p in files}
    members["REPRODUCTION.md"] = reproduction_markdown(rows, commit, mesh).encode()
    members["claims.json"] = json.dumps(rows, indent=1).encode()
    timings = json.loads((OUT / "timings.json").read_text()) if (OUT / "timings.json").exists() else {}
    manifest = {
        "commit": commit,
        "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "machine": {"platform": platform.platform(), "processor": platform.machine(), "cpus": os.cpu_count()},
        "versions": {"python": platform.python_version(),
                     **{m: _version(m) for m in ("numpy", "scipy", "matplotlib", "dolfinx", "petsc4py",
                                                 "slepc4py", "gmsh")}},
        "figure_seconds": timings,
        "claims_seconds": round(time.perf_counter() - start, 2),
        "rebuild": f"git checkout {commit.removesuffix('-dirty')} && make archive",
        "sha256": {name: sha256(data) for name, data in sorted(members.items())},
    }
    members["manifest.json"] = json.dumps(manifest, indent=1).encode()
    DIST.mkdir(exist_ok=True)
    target = DIST / f"reproduction-archive-{commit}.tar.gz"

    def write(tmp: str) -> None:
        with tarfile.open(tmp, "w:gz") as tar:
            for name, data in sorted(members.items()):
                info = tarfile.TarInfo(f"reproduction-archive-{commit}/{name}")
                info.size, info.mtime, info.mode = len(data), 0, 0o644
                tar.addfile(info, io.BytesIO(data))

    return atomic_write(target, write)


#: Exit codes of `--verify`: every file matches the manifest; some differ, are missing or extra; the archive cannot be
#: read at all (not there, not a tar.gz, truncated, no manifest).  2 is left to bad usage, as for every command.
INTACT, CHANGED, UNREADABLE = 0, 1, 3


class ArchiveError(Exception):
    """The archive cannot be read: the message says which file and why."""


def read_members(path: Path) -> dict[str, bytes]:
    """{name: bytes} of a packed archive (.tar.gz) or an unpacked one (a folder holding manifest.json, or holding the
    one folder reproduction-archive-<commit>/ that does)."""
    path = Path(path)
    if path.is_dir():
        roots = [path] if (path / "manifest.json").exists() else sorted(path.glob("reproduction-archive-*/"))
        if len(roots) != 1 or not (roots[0] / "manifest.json").exists():
            raise ArchiveError(f"{path}: a folder without manifest.json (not an unpacked archive)")
        root = roots[0]
        return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}
    try:
        with tarfile.open(path, "r:gz") as tar:
            return {m.name.split("/", 1)[1]: tar.extractfile(m).read() for m in tar.getmembers()
                    if m.isfile() and "/" in m.name}
    except FileNotFoundError:
        raise ArchiveError(f"{path}: no such file") from None
    except (tarfile.TarError, OSError, EOFError) as err:
        raise ArchiveError(f"{path}: not a readable .tar.gz archive ({type(err).__name__}: {err})") from None


def verify(path: Path) -> list[str]:
    """Names of the archive's files whose SHA-256 differs from the manifest's, or that are missing or not listed
    (empty: intact).  ArchiveError if it cannot be read.  The manifest guards against accidental change (a damaged
    copy, an edited figure); it is not a signature: whoever edits a file can update its hash too."""
    data = read_members(path)
    if "manifest.json" not in data:
        raise ArchiveError(f"{path}: no manifest.json in the archive")
    try:
        hashes = json.loads(data.pop("manifest.json"))["sha256"]
    except (ValueError, KeyError, TypeError) as err:
        raise ArchiveError(f"{path}: the manifest is not readable ({type(err).__name__})") from None
    bad = [n for n, h in hashes.items() if n not in data or sha256(data[n]) != h]
    return bad + [n for n in data if n not in hashes]


def main(argv: list[str]) -> int:
    if argv[:1] == ["--verify"]:
        if len(argv) != 2:
            print("usage: python -m figures.archive --verify ARCHIVE (a .tar.gz or an unpacked folder)",
                  file=sys.stderr)
            return 2
        try:
            bad = verify(Path(argv[1]))
        except ArchiveError as err:
            print(f"cannot read: {err}", file=sys.stderr)
            return UNREADABLE
        print("intact" if not bad else f"changed: {', '.join(bad)}")
        return CHANGED if bad else INTACT
    if argv:
        print("usage: python -m figures.archive [--verify ARCHIVE]", file=sys.stderr)
        return 2
    print(build())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
