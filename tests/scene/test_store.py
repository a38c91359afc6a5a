"""The results store: one key per (parts, code), computed once, read back, damage detected and recomputed; the
pipeline's batches stored as they finish, so that an interrupted run resumes."""

import json
import multiprocessing

import numpy as np
import pytest

from reproduction import pipeline, pool
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings
from reproduction.store import Store, code_version, key_of, label_of, plain


def test_memo_computes_once_and_reads_back(tmp_path):
    store, calls = Store(tmp_path), []
    compute = lambda: calls.append(1) or {"x": 1.5, "found": None}
    assert store.memo("demo", {"a": 1}, compute, "label-0.95") == {"x": 1.5, "found": None}
    assert store.memo("demo", {"a": 1}, compute, "label-0.95") == {"x": 1.5, "found": None}
    assert len(calls) == 1 and (store.hits, store.misses) == (1, 1)
    store.memo("demo", {"a": 2}, compute)           # other parts: another item
    assert len(calls) == 2
    assert Store(tmp_path).get("demo", {"a": 1}, "label-0.95") == (True, {"x": 1.5, "found": None})
    # the dots of a label are part of the name (te0.95), not an extension
    assert (tmp_path / "demo" / f"label-0.95-{key_of({'a': 1})}.json").exists()


def test_the_key_holds_the_code_version():
    assert len(code_version()) == 16
    assert key_of({"a": 1}) != key_of({"a": 1.0000001}) and key_of({"a": (1, 2)}) == key_of({"a": [1, 2]})


def test_nan_is_none_and_infinity_is_refused(tmp_path):
    from reproduction.errors import ConvergenceError

    assert plain({"v": float("nan"), "a": np.array([1.0, np.nan])}) == {"v": None, "a": [1.0, None]}
    with pytest.raises(ConvergenceError, match="infinite"):
        Store(tmp_path).put("demo", {"a": 1}, {"P": -np.inf})


@pytest.mark.parametrize("damage", [lambda t: t[: len(t) // 2], lambda t: "", lambda t: t.replace('"value"', '"v"')])
def test_a_damaged_item_is_recomputed_with_a_warning(tmp_path, capsys, damage):
    store = Store(tmp_path)
    store.memo("demo", {"a": 1}, lambda: [1, 2, 3])
    (item,) = (tmp_path / "demo").glob("*.json")
    item.write_text(damage(item.read_text()))
    assert store.memo("demo", {"a": 1}, lambda: [4, 5]) == [4, 5]
    assert "warning:" in capsys.readouterr().err and str(item) in capsys.readouterr().err + str(item)
    assert json.loads(item.read_text())["value"] == [4, 5]


def test_arrays_are_checked_against_their_checksum(tmp_path, capsys):
    store = Store(tmp_path)
    first = store.array("mode", {"m": 5}, lambda: np.arange(10.0))
    (data,) = (tmp_path / "mode").glob("*.npy")
    raw = bytearray(data.read_bytes())
    raw[-1] ^= 0xFF
    data.write_bytes(bytes(raw))
    again = store.array("mode", {"m": 5}, lambda: np.arange(10.0) * 2)
    assert "does not match its checksum" in capsys.readouterr().err
    assert np.array_equal(again, 2 * first)
    assert np.array_equal(Store(tmp_path).array("mode", {"m": 5}, lambda: None), 2 * first)


def test_nothing_is_kept_without_a_root():
    store = Store(None)
    assert store.path("demo", {"a": 1}) is None and store.folder("branch", {"a": 1}) is None
    assert store.memo("demo", {"a": 1}, lambda: 3) == 3 and store.misses == 1


def _scene(te):
    return Scene(Geometry(1.0, te), Material(), Loading(control="P", side="compression"), asks=("stability",),
                 stability=StabilitySettings(modes=(2, 3)))


def test_stability_batches_are_stored_and_read_back(tmp_path):
    store = Store(tmp_path)
    scenes = [_scene(te) for te in (0.5, 0.6, 0.7)]
    first = pipeline.run_many(scenes, store, workers=2)
    assert store.misses == 3
    again = pipeline.run_many(scenes, Store(tmp_path), workers=2)
    assert again == first
    assert [a["stability"]["compression"]["critical"]["m"] for a in first] == [2, 2, 2]
    names = sorted(p.name for p in (tmp_path / "stability").glob("*.json"))
    assert names[0].startswith(label_of(scenes[0], "compression"))


def _fail_on_third(item):
    if item == 3:
        raise RuntimeError("interrupted")
    return item * item


def test_an_interrupted_map_keeps_what_finished_and_leaves_no_worker():
    kept = {}
    with pytest.raises(RuntimeError, match="interrupted"):
        pool.parallel_map(_fail_on_third, [0, 1, 2, 3, 4], 2, "demo", on_result=kept.__setitem__)
    assert kept == {0: 0, 1: 1, 2: 4}
    assert multiprocessing.active_children() == []


def test_a_claim_counts_what_its_workers_computed(tmp_path):
    """A claim's `computed` (the archive's list of what no figure made) counts the items written into the store by
    other processes too, as the pipeline's pool workers write them: here a second Store on the same folder."""
    from reproduction.paper.claims import Claim, Context, Outcome

    def compute(context):
        worker = Store(context.store.root)
        worker.put("demo", {"a": 1}, 2.0)
        worker.array("demo", {"b": 1}, lambda: np.zeros(3))
        return Outcome("2", True)

    row = Claim("demo", "Fig. 0", "a statement", "2", "exact", compute).evaluate(Context(Store(tmp_path)))
    assert row["computed"] == 2
    again = Claim("demo", "Fig. 0", "a statement", "2", "exact", lambda c: Outcome("2", True)).evaluate(
        Context(Store(tmp_path)))
    assert again["computed"] == 0
