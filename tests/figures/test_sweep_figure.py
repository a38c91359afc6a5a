"""The figure of a sweep (figures/sweep.py): the failure type as hatching, one hatching per type in the legend, on
the map of two swept fields and the line plot of one; the cells around the swept values."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from figures import sweep as sweep_figure  # noqa: E402
from figures.output import check_legends  # noqa: E402


def summary(fields: dict, kinds: list) -> dict:
    """A sweep's summary (the layout of sweep.json) over `fields`, each point's failure type from `kinds`."""
    names = list(fields)
    grid = np.array(np.meshgrid(*fields.values(), indexing="ij")).reshape(len(names), -1).T
    rows = [{**dict(zip(names, map(float, point))), "stability.extension.m": 1 + k % 2,
             "stability.extension.lambda_i": 1.1 + 0.01 * k, "stability.extension.failure": kind,
             "notes": None, "reason": None} for k, (point, kind) in enumerate(zip(grid, kinds))]
    columns = [*names, "stability.extension.m", "stability.extension.lambda_i", "stability.extension.failure",
               "notes", "reason"]
    return {"fields": {n: list(v) for n, v in fields.items()}, "points": len(rows), "columns": columns, "rows": rows}


def hatched(ax) -> list:
    return [p for p in ax.patches if p.get_hatch()]


def test_the_map_hatches_each_cell_by_its_failure_type():
    kinds = ["bifurcation", "I", "bifurcation", None, "II", "I"]
    data = summary({"geometry.te": [0.9, 0.95], "material.mu_ratio": [1.0, 10.0, 100.0]}, kinds)
    fig, ax = plt.subplots()
    assert sweep_figure.draw_map(ax, data)
    cells = hatched(ax)
    assert len(cells) == 5  # the point without a type is not hatched
    by_label = {p.get_label(): p.get_hatch() for p in cells if not p.get_label().startswith("_")}
    assert set(by_label) == {"failure: bifurcation", "failure: I", "failure: II"}
    assert len(set(by_label.values())) == 3
    assert {t.get_text() for t in ax.get_legend().get_texts()} >= set(by_label)
    # the cell of (0.95, 10): te from the midpoint 0.925 to 0.975, mu^e/mu^d geometric midpoints sqrt(10), sqrt(1000)
    cell = next(p for p in cells if isinstance(p, Rectangle) and abs(p.get_x() - 0.925) < 1e-12
                and abs(p.get_y() - 10 ** 0.5) < 1e-9)
    assert cell.get_width() == pytest.approx(0.05, abs=1e-12)
    assert cell.get_height() == pytest.approx(10 ** 1.5 - 10 ** 0.5, rel=1e-12)
    check_legends(fig)
    plt.close(fig)


def test_one_swept_field_is_a_line_plot_with_hatched_bands():
    data = summary({"geometry.te": [0.9, 0.93, 0.99]}, ["I", "I", "III"])
    fig, ax = plt.subplots()
    assert sweep_figure.draw_map(ax, data)
    lines = [line for line in ax.get_lines() if line.get_label() == "stability.extension.lambda_i"]
    assert len(lines) == 1 and list(lines[0].get_ydata()) == [1.1, 1.11, 1.12]
    assert len(hatched(ax)) == 3
    check_legends(fig)
    plt.close(fig)


def test_cell_edges():
    assert sweep_figure.cell_edges(np.array([0.9, 0.95, 1.0])) == pytest.approx([0.875, 0.925, 0.975, 1.025])
    assert sweep_figure.cell_edges(np.array([1.0, 100.0])) == pytest.approx([0.1, 10.0, 1000.0])
    assert sweep_figure.cell_edges(np.array([2.0])) == pytest.approx([1.9, 2.1])


def test_a_sweep_without_a_failure_type_is_not_hatched():
    data = summary({"geometry.te": [0.9, 0.95], "material.mu_ratio": [1.0, 10.0]}, [None] * 4)
    data["columns"].remove("stability.extension.failure")
    for row in data["rows"]:
        del row["stability.extension.failure"]
    fig, ax = plt.subplots()
    assert sweep_figure.draw_map(ax, data) and not hatched(ax)
    plt.close(fig)


def test_a_threshold_at_the_largest_mode_searched_is_marked_as_unbounded():
    """A row whose stability note says its threshold is at the largest mode searched: that mode's legend entry says
    higher modes may come first; the other mode's does not."""
    data = summary({"geometry.te": [0.9, 0.95]}, [None, None])
    data["rows"][1]["notes"] = "the lowest threshold found, m = 2 at λ_i = 1.11, is at the largest mode searched: ..."
    fig, ax = plt.subplots()
    assert sweep_figure.draw_map(ax, data)
    labels = {line.get_label() for line in ax.get_lines()}
    assert "critical mode m = 1" in labels
    assert "critical mode m = 2 (the largest searched: higher modes may come first)" in labels
    plt.close(fig)
