"""The figure of a sweep (`python -m figures.report DIR` on a sweep's DIR/sweep.json): DIR/figures/sweep.png.

One swept field: the threshold λ_i (or, without a stability ask, the first headline number) against the field, each
point coloured by its critical mode.  Two swept fields: a map over both, the critical mode as the colour of each
point and the threshold as labelled contours.  A sweep with a failure type (a scene with a breakdown field: the
column `<ask>.<side>.failure`, the stability ask's first) hatches each point's cell by its type, one hatching per
type in the legend.  Points without a value (a row with a reason) are marked ×.  Every legend entry stands for
something drawn (`figures.output.check_legends`).  More than two swept fields: no figure.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from figures import markers  # noqa: E402
from figures.output import check_legends  # noqa: E402

__all__ = ["columns", "failure_column", "cell_edges", "draw", "draw_map", "HATCHES"]

#: The hatchings of the failure types, in the order the types first appear.
HATCHES = ("//", "\\\\", "xx", "..", "oo", "++", "--", "||")


#: The words of a stability answer's note where its threshold is at the largest mode searched.
UNBOUNDED = "is at the largest mode searched"

def columns(summary: dict) -> tuple[str | None, str | None]:
    """(mode column, value column) of a sweep: the first critical mode (`<ask>.<side>.m`) and its λ_i, else no
    mode and the first numeric headline column."""
    swept = set(summary["fields"])
    names = [c for c in summary["columns"] if c not in swept and c not in ("notes", "reason")]
    mode = next((c for c in names if c.endswith(".m")), None)
    if mode is not None:
        return mode, mode[:-2] + ".lambda_i"
    numeric = [c for c in names if any(isinstance(r.get(c), float) for r in summary["rows"])]
    return None, numeric[0] if numeric else None


def failure_column(summary: dict, mode_column: str | None) -> str | None:
    """The failure-type column of a sweep: that of the mode column's ask and side, else the first one."""
    failures = [c for c in summary["columns"] if c.endswith(".failure")]
    if mode_column is not None and mode_column[:-2] + ".failure" in failures:
        return mode_column[:-2] + ".failure"
    return failures[0] if failures else None


def _is_log(values: np.ndarray) -> bool:
    """Whether a swept field spans decades (μ^e/μ^d): drawn on a log axis."""
    finite = values[np.isfinite(values)]
    return bool(finite.size) and finite.min() > 0 and finite.max() >= 10 * finite.min()


def cell_edges(values: np.ndarray) -> np.ndarray:
    """The edges of the cells around sorted distinct values: midpoints (geometric on a log axis), the ends
    mirrored; one value: +-5% around it."""
    v = np.unique(values[np.isfinite(values)])
    if v.size == 1:
        return np.array([v[0] * 0.95, v[0] * 1.05]) if v[0] else np.array([-0.05, 0.05])
    log = _is_log(v)
    w = np.log(v) if log else v
    edges = np.concatenate([[1.5 * w[0] - 0.5 * w[1]], (w[1:] + w[:-1]) / 2, [1.5 * w[-1] - 0.5 * w[-2]]])
    return np.exp(edges) if log else edges


def _hatch(ax, rows: list[dict], column: str, x: np.ndarray, y: np.ndarray | None) -> None:
    """Each point's cell hatched by its failure type (a band over the whole height with one swept field)."""
    from matplotlib.patches import Rectangle

    kinds = [r.get(column) for r in rows]
    types = list(dict.fromkeys(k for k in kinds if k is not None))
    xs, xe = np.unique(x[np.isfinite(x)]), cell_edges(x)
    ys, ye = (None, None) if y is None else (np.unique(y[np.isfinite(y)]), cell_edges(y))
    labelled: set[str] = set()
    for kind, xi, yi in zip(kinds, x, x if y is None else y):
        if kind is None or not np.isfinite(xi) or not np.isfinite(yi):
            continue
        i = int(np.searchsorted(xs, xi))
        style = dict(fill=False, hatch=HATCHES[types.index(kind) % len(HATCHES)], edgecolor="0.55", lw=0,
                     zorder=0, label=f"failure: {kind}" if kind not in labelled else "_nolegend_")
        labelled.add(kind)
        if y is None:
            ax.axvspan(xe[i], xe[i + 1], **style)
        else:
            j = int(np.searchsorted(ys, yi))
            ax.add_patch(Rectangle((xe[i], ye[j]), xe[i + 1] - xe[i], ye[j + 1] - ye[j], **style))


def _values(rows: list[dict], column: str | None) -> np.ndarray:
    return np.array([np.nan if column is None or r.get(column) is None else float(r[column]) for r in rows])


def draw_map(ax, summary: dict) -> bool:
    """Draw a sweep's rows on `ax` (the line plot of one swept field, the map of two: see the module); False (and
    nothing drawn) for a sweep of more than two fields or without a value."""
    fields, rows = list(summary["fields"]), summary["rows"]
    mode_column, value_column = columns(summary)
    if len(fields) > 2 or value_column is None:
        return False
    x = _values(rows, fields[0])
    value = _values(rows, value_column)
    mode = _values(rows, mode_column)
    y = value if len(fields) == 1 else _values(rows, fields[1])
    modes = sorted({int(m) for m in mode[np.isfinite(mode)]})
    colours = plt.get_cmap("tab10" if len(modes) <= 10 else "viridis")
    unbounded = np.array([UNBOUNDED in (r.get("notes") or "") for r in rows])
    for k, m in enumerate(modes):
        pick = mode == m
        # a threshold at the largest mode searched is not the first: higher modes may come earlier
        at_top = " (the largest searched: higher modes may come first)" if unbounded[pick].any() else ""
        ax.plot(x[pick], y[pick], "s", ms=9 if len(fields) == 2 else 6, ls="none",
                color=colours(k % 10 if len(modes) <= 10 else k / max(len(modes) - 1, 1)),
                label=f"critical mode m = {m}{at_top}")
    if mode_column is None:
        ax.plot(x, y, "o", ls="none", color="k", label=value_column)
    missing = ~np.isfinite(value)
    if missing.any():
        ax.plot(x[missing], (y if len(fields) == 2 else np.zeros_like(x))[missing], "x", color="k", ls="none",
                label="no value (the row's notes or reason say why)")
    failure = failure_column(summary, mode_column)
    if failure is not None:
        _hatch(ax, rows, failure, x, None if len(fields) == 1 else y)
    if len(fields) == 1:
        if mode_column is not None:
            ax.plot(x[~missing], value[~missing], "-", color="0.6", lw=1, label=value_column)
        markers.finish(ax, xlabel=fields[0], ylabel=value_column)
    else:
        _contours(ax, x, y, value)
        markers.finish(ax, xlabel=fields[0], ylabel=fields[1])
    for values, axis in ((x, "x"), (y if len(fields) == 2 else None, "y")):
        finite = None if values is None else values[np.isfinite(values)]
        if finite is None or not finite.size:
            continue
        lo, hi = finite.min(), finite.max()
        if _is_log(finite):  # a field swept over decades (mu^e/mu^d): log axis, 6% margins
            getattr(ax, f"set_{axis}scale")("log")
            pad = (hi / lo) ** 0.06
            getattr(ax, f"set_{axis}lim")(lo / pad, hi * pad)
        elif hi > lo:  # the contours stick to the data's edges: margins so the edge markers show
            getattr(ax, f"set_{axis}lim")(lo - 0.06 * (hi - lo), hi + 0.06 * (hi - lo))
    ax.legend(fontsize=7, loc="best")
    title = f"sweep of {summary['points']} points: {value_column}"
    ax.set_title(title + (" (contours)" if len(fields) == 2 else ""), fontsize=9)
    return True


def draw(out: Path) -> Path | None:
    """Draw DIR/figures/sweep.png from DIR/sweep.json (None for a sweep of more than two fields or no value)."""
    summary = json.loads((Path(out) / "sweep.json").read_text(encoding="utf-8"))
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if not draw_map(ax, summary):
        plt.close(fig)
        return None
    check_legends(fig)
    path = Path(out) / "figures" / "sweep.png"
    path.parent.mkdir(exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _contours(ax, x: np.ndarray, y: np.ndarray, value: np.ndarray) -> None:
    """Labelled contours of `value` over the grid of the two swept fields (where it has at least 2 x 2 points)."""
    xs, ys = np.unique(x), np.unique(y)
    if len(xs) < 2 or len(ys) < 2:
        return
    grid = np.full((len(ys), len(xs)), np.nan)
    for xi, yi, v in zip(x, y, value):
        grid[np.searchsorted(ys, yi), np.searchsorted(xs, xi)] = v
    if np.isfinite(grid).sum() < 4 or np.nanmin(grid) == np.nanmax(grid):
        return
    lines = ax.contour(xs, ys, np.ma.masked_invalid(grid), colors="k", linewidths=0.8)
    ax.clabel(lines, fontsize=7, fmt="%.3g")
