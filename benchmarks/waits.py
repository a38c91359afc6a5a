"""`python -m benchmarks.waits`: the waits a user sees (`make test`, `make figures`, `make archive`), before and after
a change, into docs/data/waits.csv (docs/benchmarks.md cites it).

The test suite from the per-test durations of a run (a JUnit XML file, `pytest --junitxml`): their sum, the longest
group of tests one worker must run in one go, and the wall time of two workers scheduled as pytest-xdist's
`--dist loadgroup` schedules them (a group at a time, a worker taking another group when at most two of its tests
are left), for the groups of the old rule (one per file, the gallery files together, in file order) and of
tests/conftest.py (tests joined by the fixtures they share, costliest first).  The commands from the CPU seconds and
the wall time of `/usr/bin/time -v` reports.  Not one of `make bench`'s modules: it reads measurements, it makes none.

    python -m benchmarks.waits --suite-before A.xml --suite-after B.xml \\
        --figures-before F0.time --figures-after F1.time --archive-before A0.time --archive-after A1.time
"""

from __future__ import annotations

import argparse
import re
import sys
import xml.etree.ElementTree as ET
from collections import deque
from pathlib import Path

from reproduction.files import write_csv

CSV = Path(__file__).resolve().parents[1] / "docs" / "data" / "waits.csv"
GALLERY_FILES = ("test_docs.py", "test_examples.py")


def durations(junit: Path) -> dict[str, float]:
    """{test id: seconds} of a JUnit XML report (set-up, call and tear-down)."""
    out = {}
    for case in ET.parse(junit).getroot().iter("testcase"):
        if case.find("skipped") is not None:
            continue
        path = case.get("classname", "").replace(".", "/")
        module, _, cls = path.partition("/Test")
        name = f"{module}.py::" + (f"Test{cls}::" if cls else "") + case.get("name")
        out[name] = out.get(name, 0.0) + float(case.get("time", 0.0))
    return out


def file_groups(tests: dict[str, float]) -> list[list[float]]:
    """The old rule: one group per file (the gallery files together), in file order."""
    units: dict[str, list[float]] = {}
    for test, seconds in tests.items():
        name = test.split("::")[0]
        units.setdefault("gallery" if name.rsplit("/", 1)[-1] in GALLERY_FILES else name, []).append(seconds)
    return [units[k] for k in sorted(units)]


def fixture_groups(tests: dict[str, float], paths: list[str]) -> list[list[float]]:
    """tests/conftest.py's groups of the tests collected from `paths`, costliest first (tests not in `tests` left
    out: they did not run)."""
    import pytest

    found: dict[str, str] = {}

    class Groups:
        def pytest_collection_finish(self, session):
            for item in session.items:
                found[item.nodeid] = item.get_closest_marker("xdist_group").args[0]

    pytest.main(["--collect-only", "-q", "-p", "no:cacheprovider", *paths], plugins=[Groups()])
    units: dict[str, list[float]] = {}
    for test, group in found.items():
        if test in tests:
            units.setdefault(group, []).append(tests[test])
    return sorted(units.values(), key=lambda u: -sum(u))


def schedule(units: list[list[float]], workers: int = 2) -> float:
    """The wall time of `workers` running the groups as xdist's loadgroup scheduler hands them out: one group each,
    a second at once, and another whenever a worker has at most two tests left."""
    queue = deque(units)
    pending = [deque() for _ in range(workers)]
    clock = [0.0] * workers
    for _ in range(2):
        for p in pending:
            if queue and (not p or len(p) <= 2):
                p.extend(queue.popleft())
    while any(pending):
        k = min((j for j in range(workers) if pending[j]), key=lambda j: clock[j] + pending[j][0])
        clock[k] += pending[k].popleft()
        if queue and len(pending[k]) <= 2:
            pending[k].extend(queue.popleft())
    return max(clock)


def time_report(path: Path) -> tuple[float, float]:
    """(CPU seconds, user and system, children included; wall seconds) of a `/usr/bin/time -v` report."""
    text = path.read_text()
    cpu = sum(float(re.search(rf"{k} time \(seconds\): ([\d.]+)", text).group(1)) for k in ("User", "System"))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text).group(1)
    seconds = 0.0
    for part in wall.split(":"):
        seconds = 60 * seconds + float(part)
    return cpu, seconds


def suite_rows(before: Path, after: Path, paths: list[str]) -> list[dict]:
    old, new = durations(before), durations(after)
    old_units, new_units = file_groups(old), fixture_groups(new, paths)
    setting = ("2 workers; the per-test durations of the runs given (pytest --junitxml), grouped and ordered by the "
               "old rule before, by tests/conftest.py after; the rest of the machine loaded")
    rows = [("make test: sum of the test durations (s)", sum(map(sum, old_units)), sum(map(sum, new_units))),
            ("make test: longest group (s)", max(map(sum, old_units)), max(map(sum, new_units))),
            ("make test: two workers as loadgroup schedules them (s)", schedule(old_units), schedule(new_units))]
    return [{"measure": m, "setting": setting, "before": round(b, 1), "after": round(a, 1),
             "ratio": round(b / a, 2)} for m, b, a in rows]


def command_rows(name: str, before: list[Path], after: list[Path], setting: str) -> list[dict]:
    """CPU and wall seconds before and after, each summed over its reports (a command run in parts)."""
    (cpu0, wall0), (cpu1, wall1) = ([sum(x) for x in zip(*map(time_report, side))] for side in (before, after))
    return [{"measure": f"{name}: {kind} (s)", "setting": setting, "before": round(b, 1), "after": round(a, 1),
             "ratio": round(b / a, 2) if a else None} for kind, b, a in (("CPU", cpu0, cpu1), ("wall", wall0, wall1))]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.waits", description=__doc__.splitlines()[0])
    for name in ("suite", "figures", "archive"):
        many = {} if name == "suite" else {"nargs": "+"}  # a command's reports: summed
        parser.add_argument(f"--{name}-before", type=Path, **many)
        parser.add_argument(f"--{name}-after", type=Path, **many)
    parser.add_argument("--paths", nargs="*", default=["tests"], help="what the suite collected (default: tests)")
    parser.add_argument("--out", type=Path, default=CSV)
    args = parser.parse_args(argv)
    rows = []
    if args.suite_before and args.suite_after:
        rows += suite_rows(args.suite_before, args.suite_after, args.paths)
    if args.figures_before and args.figures_after:
        rows += command_rows("make figures (empty store)", args.figures_before, args.figures_after,
                             "coarse mesh, 2 cores, the rest of the machine loaded")
    if args.archive_before and args.archive_after:
        rows += command_rows("make archive after make figures", args.archive_before, args.archive_after,
                             "coarse mesh, 2 cores, the store of make figures, the rest of the machine loaded")
    if not rows:
        parser.error("give at least one pair of --X-before and --X-after")
    write_csv(args.out, rows, {"command": "python -m benchmarks.waits " + " ".join(sys.argv[1:])})
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
