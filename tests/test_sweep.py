"""Figure sweeps save each result as it comes, and an interrupted sweep resumes from them."""

import importlib
import os

import pytest


def square_or_fail(item):
    value, marker_dir, fail_at = item
    open(os.path.join(marker_dir, f"call-{value}"), "a").close()
    if value == fail_at:
        raise RuntimeError("interrupted")
    return value * value


@pytest.fixture
def output(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRODUCTION_FIGURES_OUT", str(tmp_path / "out"))
    import figures.output
    yield importlib.reload(figures.output)
    monkeypatch.delenv("REPRODUCTION_FIGURES_OUT")
    importlib.reload(figures.output)


def test_interrupted_sweep_resumes_from_saved_results(output, tmp_path):
    marks = tmp_path / "marks"
    marks.mkdir()
    items = [(v, str(marks), 3) for v in range(5)]
    with pytest.raises(RuntimeError, match="interrupted"):
        output.sweep(square_or_fail, items, "demo", workers=1)
    for p in marks.iterdir():
        p.unlink()
    # the rerun: item 3 no longer fails (a changed item is a new item); items 0-2 come from disk
    items[3] = (3, str(marks), None)
    assert output.sweep(square_or_fail, items, "demo", workers=1) == [0, 1, 4, 9, 16]
    called = {p.name for p in marks.iterdir()}
    assert "call-3" in called and not called & {"call-0", "call-1", "call-2"}


def test_saved_results_are_reused_not_recomputed(output, tmp_path):
    marks = tmp_path / "marks"
    marks.mkdir()
    items = [(v, str(marks), None) for v in range(4)]
    assert output.sweep(square_or_fail, items, "again", workers=1) == [0, 1, 4, 9]
    for p in marks.iterdir():
        p.unlink()
    assert output.sweep(square_or_fail, items, "again", workers=1) == [0, 1, 4, 9]
    assert list(marks.iterdir()) == []  # nothing was called the second time
