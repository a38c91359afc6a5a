"""`python -m benchmarks.waits`: the waits a user sees (`make test`, `make figures`, `make archive`), before and after
a change, into docs/data/waits.csv (docs/benchmarks.md cites it).

The test suite from the per-test durations of a run (a JUnit XML file, `pytest --junitxml`, or the durations JSON
that tests/conftest.py keeps in pytest's cache, `.pytest_cache/v/reproduction/durations`): their sum (the suite's
work, whatever the schedule) and the longest group of tests one worker must run in one go (the groups of
tests/conftest.py), and the wall time of two workers as xdist's `--dist loadgroup` hands those groups out; the
commands (`make test` itself, `make figures`, `make archive`) from the CPU and wall seconds of `/usr/bin/time -v`
or `time` reports.  `--setting` says where it was measured.  Not one of `make bench`'s modules: it reads
measurements, it makes none.

    python -m benchmarks.waits --suite-before A.json --suite-after B.json \\
        --test-before T0.time --test-after T1.time --setting "quiet 2-core machine, clean clone"
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import sys
import xml.etree.ElementTree as ET
from collections import deque
from pathlib import Path

from reproduction.files import write_csv

CSV = Path(__file__).resolve().parents[1] / "docs" / "data" / "waits.csv"


def durations(report: Path) -> dict[str, float]:
    """{test id: seconds} of a JUnit XML report (set-up, call and tear-down) or of a durations JSON file."""
    if report.suffix != ".xml":
        return {test: float(seconds) for test, seconds in json.loads(report.read_text()).items()}
    out = {}
    for case in ET.parse(report).getroot().iter("testcase"):
        if case.find("skipped") is not None:
            continue
        path = case.get("classname", "").replace(".", "/")
        module, _, cls = path.partition("/Test")
        name = f"{module}.py::" + (f"Test{cls}::" if cls else "") + case.get("name")
        out[name] = out.get(name, 0.0) + float(case.get("time", 0.0))
    return out


def fixture_groups(tests: dict[str, float], paths: list[str]) -> list[list[float]]:
    """tests/conftest.py's groups of the tests collected from `paths`, costliest first (tests not in `tests` left
    out: they did not run)."""
    import pytest

    found: dict[str, str] = {}

    class Groups:
        def pytest_collection_finish(self, session):
            for item in session.items:
                found[item.nodeid] = item.get_closest_marker("xdist_group").args[0]

    with contextlib.redirect_stdout(io.StringIO()):  # the collected ids are not the report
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
    """(CPU seconds, user and system, children included; wall seconds) of a `/usr/bin/time -v` report or of the
    shell's `time` (its `real`, `user` and `sys` lines)."""
    text = path.read_text()
    shell = {k: 60 * float(m) + float(x) for k, m, x in re.findall(r"^(real|user|sys)\s+(\d+)m([\d.]+)s$", text, re.M)}
    if shell:
        return shell["user"] + shell["sys"], shell["real"]
    cpu = sum(float(re.search(rf"{k} time \(seconds\): ([\d.]+)", text).group(1)) for k in ("User", "System"))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text).group(1)
    seconds = 0.0
    for part in wall.split(":"):
        seconds = 60 * seconds + float(part)
    return cpu, seconds


def suite_rows(before: Path, after: Path, paths: list[str], setting: str) -> list[dict]:
    """The sum of the per-test durations and the longest group (tests/conftest.py's groups of the tests collected
    from `paths`; a test of the run before that is no longer collected counts in the sum only)."""
    old, new = durations(before), durations(after)
    old_units, new_units = fixture_groups(old, paths), fixture_groups(new, paths)
    setting = f"2 workers, the per-test durations of each run; {setting}"
    rows = [("make test: sum of the test durations (s)", sum(old.values()), sum(new.values())),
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
    for name in ("suite", "test", "figures", "archive", "archive-alone"):
        many = {} if name == "suite" else {"nargs": "+"}  # a command's reports: summed
        parser.add_argument(f"--{name}-before", type=Path, **many)
        parser.add_argument(f"--{name}-after", type=Path, **many)
    parser.add_argument("--paths", nargs="*", default=["tests"], help="what the suite collected (default: tests)")
    parser.add_argument("--setting", default="the project's 2-core machine, the rest of the machine loaded",
                        help="where the runs were measured (the CSV's setting column)")
    parser.add_argument("--out", type=Path, default=CSV)
    args = parser.parse_args(argv)
    rows = []
    if args.suite_before and args.suite_after:
        rows += suite_rows(args.suite_before, args.suite_after, args.paths, args.setting)
    commands = (("test", "make test", "2 workers"), ("figures", "make figures (empty store)", "coarse mesh"),
                ("archive", "make archive after make figures", "coarse mesh, the store of make figures"),
                ("archive_alone", "make archive (empty store)", "coarse mesh"))
    for name, label, what in commands:
        before, after = getattr(args, f"{name}_before"), getattr(args, f"{name}_after")
        if before and after:
            rows += command_rows(label, before, after, f"{what}; {args.setting}")
    if not rows:
        parser.error("give at least one pair of --X-before and --X-after")
    given = sys.argv[1:] if argv is None else argv
    write_csv(args.out, rows, {"command": "python -m benchmarks.waits " + " ".join(given)})
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
