"""`python -m figures.archive`: the paper-reproduction archive.

dist/reproduction-archive-<commit>.tar.gz holds every figure (PDF, PNG), its data (CSV) and its scenes
(JSON) from figures/out/, REPRODUCTION.md (one row per published number or claim, from
`reproduction.claims`), claims.json, and manifest.json: the software versions, the commit, the date, the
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


def reproduction_markdown(rows: list[dict], commit: str) -> str:
    from reproduction.claims import markdown_table

    counts = {s: sum(r["status"] == s for r in rows) for s in ("reproduced", "differs")}
    return (f"# Reproduction record\n\nCommit {commit}. {counts['reproduced']} statements reproduced, "
            f"{counts['differs']} differ (each with its reason; see docs/reproduction.md for the evidence).\n\n"
            + markdown_table(rows))


def build() -> Path:
    from reproduction.claims import evaluate

    commit = _commit()
    files = sorted(p for p in OUT.glob("*") if p.is_file() and not p.name.startswith("."))
    if not any(p.suffix == ".csv" for p in files):
        raise SystemExit("error: figures/out/ has no figure data: run `make figures` first")
    start = time.perf_counter()
    rows = evaluate()
    members = {f"figures/{p.name}": p.read_bytes() for p in files}
    members["REPRODUCTION.md"] = reproduction_markdown(rows, commit).encode()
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


def verify(path: Path) -> list[str]:
    """Names of the archive members whose SHA-256 differs from the manifest's (empty: intact)."""
    with tarfile.open(path) as tar:
        data = {m.name.split("/", 1)[1]: tar.extractfile(m).read() for m in tar.getmembers() if m.isfile()}
    manifest = json.loads(data.pop("manifest.json"))
    bad = [n for n, h in manifest["sha256"].items() if n not in data or sha256(data[n]) != h]
    return bad + [n for n in data if n not in manifest["sha256"]]


def main(argv: list[str]) -> int:
    if argv[:1] == ["--verify"]:
        bad = verify(Path(argv[1]))
        print("intact" if not bad else f"changed: {', '.join(bad)}")
        return 1 if bad else 0
    print(build())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
