"""scripts/which_branch_table.py: the table of a which-branch study read from the pieces its store keeps."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from reproduction.studies import which_branch as branches3d
from tests.studies.test_which_branch import rows_through_a_limit

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "which_branch_table.py"


def _script():
    spec = importlib.util.spec_from_file_location("which_branch_table", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _path(name: str, seed_type: str | None = None) -> dict:
    """A kept path on the rows of `rows_through_a_limit` (limit at P = -0.046, barrier 2.5 (P + 0.046)^2), its
    distance to O(2)^- growing by 0.01 a row."""
    rows = [{**r, "type": seed_type or name, "type_distance": 0.01 * k, "distances": {"O(2)^-": 0.01 * k, "D5^d": 3.0}}
            for k, r in enumerate(rows_through_a_limit())]
    return {"imperfection": {"type": seed_type or name, "distance": 0.5 if seed_type else 0.0}, "status": "stopped",
            "rows": rows, "limit": {"P": -0.046, "A": 0.015, "a": 0.015, "index": 6}, "type": "O(2)^-",
            "type_distance": 0.02, "A": 0.081, "stability_end": {"n_unstable": 1, "lowest": [[-1.4, 5], [0.1, 5]]}}


def test_the_table_of_a_study_part_way_reads_each_kept_path(tmp_path, capsys):
    kept = tmp_path / "which-branch-path"
    kept.mkdir()
    threshold = {"mesh": "coarse", "dofs": 100, "first": {"P": -0.04 / branches3d.START_FRACTION, "m": 5,
                                                          "multiplicity": 11, "split": 0.004}}
    for name, value in (("threshold", threshold), ("seed 2", _path("seed 2", "D2^d")), ("O(2)^-", _path("O(2)^-"))):
        (kept / f"x-{name.replace(' ', '')}.json").write_text(json.dumps({"parts": {"run": name}, "value": value}))
    script = _script()
    rows = script.rows_of(*script.kept_pieces(tmp_path))
    assert [r["imperfection"] for r in rows] == ["O(2)^-", "random, seed 2 (nearest D2^d, 0.5)"]
    first = rows[0]
    assert first["limit P̄ (P̄/P̄_c)"] == "-0.046000 (1.0350)" and first["points"] == 15
    assert first["largest distance to its type up to the limit"] == "0.06"  # the sixth row's, at the limit
    # the common loads run from 0.9 P̄_c = -0.04 to the lowest limit, -0.046: the barrier 2.5 (P + 0.046)^2
    assert float(first["barrier at P̄ = -0.040000"]) == pytest.approx(2.5 * 0.006**2, rel=1e-3)
    assert float(first["barrier at P̄ = -0.044500"]) == pytest.approx(2.5 * 0.0015**2, rel=1e-3)
    assert rows[1]["largest distance to its type up to the limit"] == "—"
    # the odd degrees' share at the end, where the rows carry each degree (here a_3 = a_4: one half)
    assert rows[0]["odd degrees at the end"] == "not recorded"
    paths = script.kept_pieces(tmp_path)[1]
    paths["O(2)^-"]["rows"][-1]["rms_by_degree"] = [0.0, 0.01, 0.01] + [0.0] * 8
    assert script.rows_of(threshold, paths)[0]["odd degrees at the end"] == "0.50"
    script.main([str(tmp_path), "--csv", str(tmp_path / "table.csv")])
    assert "2 paths kept" in capsys.readouterr().out and "seed 2" in (tmp_path / "table.csv").read_text()
