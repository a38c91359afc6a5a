"""benchmarks/waits.py: the wall time of two xdist workers from per-test durations (docs/benchmarks.md)."""

from benchmarks.waits import schedule


def test_loadgroup_schedule_gives_a_second_group_at_once_and_the_long_group_last_costs_most():
    """xdist gives each worker a second group while it has at most two tests left (three 1-test groups: one worker
    runs 2 + 5 s); a long group that comes last ends after the others (7 s), first it runs beside them (6 s)."""
    assert schedule([[2.0], [3.0], [5.0]]) == 7.0
    assert schedule([[1.0], [1.0], [1.0], [1.0], [5.0]]) == 7.0
    assert schedule([[5.0], [1.0], [1.0], [1.0], [1.0]]) == 6.0
    # a group's tests stay on one worker: a group of four 1 s tests beside one of 4 s ends at 4 s
    assert schedule([[1.0] * 4, [4.0]]) == 4.0
