"""benchmarks/waits.py: the wall time of two xdist workers from per-test durations (docs/benchmarks.md)."""

import csv
from pathlib import Path

import pytest

from benchmarks.waits import durations, main, schedule, time_report


def test_loadgroup_schedule_gives_a_second_group_at_once_and_the_long_group_last_costs_most():
    """xdist gives each worker a second group while it has at most two tests left (three 1-test groups: one worker
    runs 2 + 5 s); a long group that comes last ends after the others (7 s), first it runs beside them (6 s)."""
    assert schedule([[2.0], [3.0], [5.0]]) == 7.0
    assert schedule([[1.0], [1.0], [1.0], [1.0], [5.0]]) == 7.0
    assert schedule([[5.0], [1.0], [1.0], [1.0], [1.0]]) == 6.0
    # a group's tests stay on one worker: a group of four 1 s tests beside one of 4 s ends at 4 s
    assert schedule([[1.0] * 4, [4.0]]) == 4.0


def test_time_reports_of_usr_bin_time_and_of_the_shell_give_cpu_and_wall(tmp_path):
    gnu = tmp_path / "gnu.time"
    gnu.write_text("\tUser time (seconds): 1276.84\n\tSystem time (seconds): 36.93\n"
                   "\tElapsed (wall clock) time (h:mm:ss or m:ss): 11:43.79\n")
    shell = tmp_path / "shell.time"
    shell.write_text("\nreal\t11m43.797s\nuser\t21m16.846s\nsys\t0m36.937s\n")
    for path, cpu, wall in ((gnu, 1313.77, 703.79), (shell, 1313.783, 703.797)):
        assert time_report(path) == pytest.approx((cpu, wall), abs=1e-6)


def test_durations_read_from_the_cache_json_and_from_junit_xml(tmp_path):
    cache = tmp_path / "durations"
    cache.write_text('{"tests/a.py::test_x": 1.5, "tests/a.py::test_y": 2}')
    junit = tmp_path / "run.xml"
    junit.write_text('<testsuites><testsuite><testcase classname="tests.a" name="test_x" time="1.5"/>'
                     '<testcase classname="tests.a" name="test_y" time="2"/>'
                     '<testcase classname="tests.a" name="test_z" time="9"><skipped/></testcase>'
                     '</testsuite></testsuites>')
    assert durations(cache) == durations(junit) == {"tests/a.py::test_x": 1.5, "tests/a.py::test_y": 2.0}


def test_the_command_writes_a_row_per_measure_with_its_setting_and_ratio(tmp_path):
    before, after = tmp_path / "before.time", tmp_path / "after.time"
    before.write_text("real\t8m00.000s\nuser\t10m00.000s\nsys\t0m00.000s\n")
    after.write_text("real\t2m00.000s\nuser\t4m00.000s\nsys\t1m00.000s\n")
    out = tmp_path / "waits.csv"
    assert main(["--archive-alone-before", str(before), "--archive-alone-after", str(after), "--setting", "here",
                 "--out", str(out)]) == 0
    rows = list(csv.DictReader(line for line in out.read_text().splitlines() if not line.startswith("#")))
    assert [row["measure"] for row in rows] == [f"make archive (empty store): {m} (s)" for m in ("CPU", "wall")]
    assert [float(row["ratio"]) for row in rows] == [2.0, 4.0] and all(row["setting"].endswith("here") for row in rows)


def test_the_documented_table_is_the_csv():
    """docs/benchmarks.md's table of values shows each row of docs/data/waits.csv, and no other."""
    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "data" / "waits.csv").read_text()
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    table = [line for line in (root / "docs" / "benchmarks.md").read_text().splitlines()
             if line.startswith("| ") and not line.startswith("| measure")]
    assert rows and len(table) == len(rows)
    for row in rows:
        assert f"| {row['measure']} | {row['before']} | {row['after']} | {row['ratio']} |" in table, row["measure"]
