"""Sweeps of scenes (`[sweep]`, `reproduction.pipeline.sweep`): the points, their validation, the local pool and Dask
giving the same rows, the store making a rerun compute nothing, a point the balloon cannot reach, a scheduler that
does not answer, and (slow) a Dask worker killed in the middle of a sweep."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import pytest

from reproduction import pipeline
from reproduction.errors import InputError
from reproduction.pipeline import executors, sweep
from reproduction.scene import Scene, formats
from reproduction.scene import sweep as scene_sweep
from reproduction.store import Store

ROOT = Path(__file__).resolve().parents[2]
PYTHON = sys.executable

#: A cheap scene: the impedance thresholds of four modes in compression, the equilibria at the loads.
BASE = {"name": "sweep test", "asks": ["fundamental", "stability"],
        "geometry": {"td": 0.9, "te": 0.95}, "material": {"mu_ratio": 10.0},
        "loading": {"V": 0.3, "P": 0.1, "side": "compression"}, "stability": {"modes": "1-4"}}


def scene_data(**fields) -> dict:
    return {**BASE, "sweep": fields}


# --- the points -------------------------------------------------------------------------------------------------
def test_range_and_list_make_the_product_of_points():
    """"a:b:n" is n evenly spaced values from a to b; the points are the product, the last field fastest."""
    found, points = sweep.points(scene_data(**{"geometry.te": "0.8:0.9:3", "loading.V": [0.1, 0.2]}))
    assert found.size == 6 and len(points) == 6
    assert [v["geometry.te"] for v, _ in points] == pytest.approx([0.8, 0.8, 0.85, 0.85, 0.9, 0.9], abs=1e-15)
    assert [v["loading.V"] for v, _ in points] == [0.1, 0.2] * 3
    values, scene = points[3]
    assert scene.geometry.te == values["geometry.te"] and scene.loading.V == 0.2
    assert scene.asks == ("fundamental", "stability") and scene.geometry.td == 0.9
    assert scene_sweep.parse_values("material.mu_ratio", "5:7:1") == (5.0,)
    assert scene_sweep.parse_values("stability.scan_points", "3:9:4") == (3, 5, 7, 9)
    unquoted = tomllib.loads("[sweep]\ngeometry.te = [0.8, 0.9]\n")["sweep"]  # TOML: a nested table
    assert scene_sweep.sweep_of(unquoted).fields == (("geometry.te", (0.8, 0.9)),)


@pytest.mark.parametrize("table, words", [
    ({"geometry.tee": [0.8]}, "did you mean 'geometry.te'"),
    ({"geometry.te": []}, "empty list"),
    ({"geometry.te": "0.8:0.9:0"}, "n = 0"),
    ({"geometry.te": "0.8:0.9:2.5"}, "n = 2.5"),
    ({"geometry.te": "0.8:0.9"}, "range \"a:b:n\""),
    ({"geometry.te": [0.8, 2.0]}, "[sweep] the point geometry.te = 2.0: radius ratio t^e = 2.0 is outside"),
    ({"geometry.te": ["thin"]}, "must be a number"),
    ({"material.model": ["gent"]}, "not a numeric scene field"),
    ({}, "[sweep] must be a table"),
])
def test_bad_sweep_is_refused_in_one_line(table, words):
    with pytest.raises(InputError) as err:
        sweep.points({**BASE, "sweep": table})
    assert words in str(err.value) and "\n" not in str(err.value)


def test_a_scene_read_with_its_sweep_is_the_scene_without_it(capsys):
    """`Scene.from_dict` validates the `[sweep]` table and reads the scene without it, with a warning line on stderr
    (the project's logger writes there itself, whether or not a program configured logging)."""
    scene = Scene.from_dict(scene_data(**{"geometry.te": [0.8, 0.9]}))
    assert scene == Scene.from_dict(BASE)
    assert "warning: [sweep] makes 2 scenes" in capsys.readouterr().err
    with pytest.raises(InputError, match="empty list"):
        Scene.from_dict(scene_data(**{"geometry.te": []}))


def test_bad_scheduler_addresses():
    for address, words in (("local:0", "1 to 256 workers"), ("localhost", "local:N"),
                           ("http://x:1", "tcp://HOST:PORT")):
        with pytest.raises(InputError, match=words):
            executors.executor(address, 1)


# --- rows, the store and the executors -------------------------------------------------------------------------
SWEPT = {"geometry.te": [0.8, 0.95], "loading.P": [0.1, 50.0]}


def store_names(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "store" / sweep.KIND).iterdir())


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    return out, sweep.run_sweep(scene_data(**SWEPT), out, workers=2, quiet=True)


def test_rows_are_the_pipeline_answers_of_each_point(local_run):
    """Each row holds the headline numbers of `pipeline.run` on the point's scene; P̄ = 50 is beyond the balloon's
    pressure maximum: its row completes with the reason."""
    out, summary = local_run
    assert summary["points"] == 4 and summary["computed"] == 4 and summary["from_store"] == 0
    rows = summary["rows"]
    for (values, scene), row in zip(sweep.points(scene_data(**SWEPT))[1], rows):
        assert {k: row[k] for k in values} == values
        if values["loading.P"] == 50.0:
            assert "no equilibrium carries the loads" in row["reason"]
            assert "stability.compression.m" not in row
            continue
        answers = pipeline.run(scene, Store(None), quiet=True)
        critical = answers["stability"]["compression"]["critical"]
        state = answers["fundamental"]["solutions"][0]
        assert row["stability.compression.m"] == critical["m"] and row["reason"] is None
        assert row["stability.compression.lambda_i"] == pytest.approx(critical["lambda_i"], rel=1e-12)
        assert row["fundamental.lambda_i"] == pytest.approx(state["lambda_i"], rel=1e-12)
        assert row["fundamental.P"] == pytest.approx(0.1, rel=1e-9)
    saved = json.loads((out / "sweep.json").read_text())
    assert saved["rows"] == rows and saved["failed"] == 2
    csv_lines = [line for line in (out / "sweep.csv").read_text().splitlines() if not line.startswith("#")]
    assert csv_lines[0].startswith("geometry.te,loading.P,") and len(csv_lines) == 5


def test_a_rerun_computes_no_point(local_run):
    out, summary = local_run
    again = sweep.run_sweep(scene_data(**SWEPT), out, workers=2, quiet=True)
    assert again["computed"] == 0 and again["from_store"] == 4
    assert again["rows"] == summary["rows"]


def test_a_scene_file_is_read_like_its_data(local_run, tmp_path):
    """`run_sweep` takes a scene file's path as `run` does: the same points, read back from the same store."""
    out, summary = local_run
    path = tmp_path / "sweep.toml"
    path.write_text(formats.toml_text(scene_data(**SWEPT)))
    again = sweep.run_sweep(path, None, store=out / "store", quiet=True)
    assert again["from_store"] == 4 and again["rows"] == summary["rows"]


def test_dask_local_cluster_gives_identical_rows(local_run, tmp_path):
    """`--scheduler local:2` and the local pool: the same store keys, the same numbers to the last digit."""
    out, summary = local_run
    dask = sweep.run_sweep(scene_data(**SWEPT), tmp_path, scheduler="local:2", quiet=True)
    assert dask["computed"] == 4
    assert json.dumps(dask["rows"]) == json.dumps(summary["rows"])
    assert store_names(tmp_path) == store_names(out)


def worker_state(_) -> tuple[list, bool | None]:
    """(this process's allocator setting, whether a Dask worker here runs its profiler; None outside Dask)."""
    try:
        from distributed import get_worker

        profiling = "profile" in get_worker().periodic_callbacks
    except ValueError:  # not in a Dask worker
        profiling = None
    return list(executors._TUNED), profiling


def test_workers_run_points_with_the_allocator_set_and_no_profiler():
    """The local pool's workers and Dask's set the allocator (`tune_allocator`) before a point, Dask's stop their
    profiler; a sweep in this process leaves this process alone; `tune=False` leaves the workers as they start."""
    for scheduler, workers, tune, want in ((None, 2, True, ([True], None)), (None, 1, True, ([], None)),
                                           (None, 2, False, ([], None)), ("local:2", 2, True, ([True], False))):
        out: dict = {}
        with executors.executor(scheduler, workers, tune=tune) as ex:
            ex.map(worker_state, [0, 1], lambda k, result, error: out.update({k: (result, error)}))
        assert out == {0: (want, None), 1: (want, None)}, (scheduler, workers, tune)
    assert executors._TUNED == []  # this process's allocator is as it started


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_scheduler_that_does_not_answer_is_refused(tmp_path):
    """The command exits with one line (exit code 2) after the connect timeout, before any point runs."""
    scene = tmp_path / "sweep.json"
    scene.write_text(json.dumps(scene_data(**{"geometry.te": [0.9]})))
    address = f"tcp://127.0.0.1:{free_port()}"
    done = subprocess.run([PYTHON, "-m", "reproduction", "run", str(scene), "--out", str(tmp_path / "out"),
                           "--scheduler", address], capture_output=True, text=True, cwd=ROOT,
                          timeout=executors.CONNECT_SECONDS + 30)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "no Dask scheduler answers" in lines[0] and address in lines[0]
    assert not (tmp_path / "out" / "sweep.csv").exists()


# --- a worker killed in the middle of a sweep (slow) ---------------------------------------------------------------
@pytest.mark.slow
def test_a_killed_worker_costs_only_its_point(tmp_path):
    """A scheduler and two workers as separate processes; one worker is killed with SIGKILL mid-sweep of 40 points:
    the sweep completes with 40 rows, and the rerun computes 0."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    address_file = tmp_path / "scheduler.json"
    started = [subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port",
                                 "0", "--scheduler-file", str(address_file), "--no-dashboard"], cwd=ROOT, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(300):
            if address_file.exists() and address_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(address_file.read_text())["address"]
        workers = [subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                     "--no-nanny", "--no-dashboard"], cwd=ROOT, env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for _ in range(2)]
        started += workers
        data = {**BASE, "asks": ["stability"], "stability": {"modes": "1-8"},
                "sweep": {"geometry.te": "0.8:0.97:10", "material.mu_ratio": [1.0, 3.0, 10.0, 30.0]}}
        result: dict = {}
        thread = threading.Thread(target=lambda: result.update(
            sweep.run_sweep(data, tmp_path / "out", scheduler=address, quiet=True)))
        thread.start()
        folder = tmp_path / "out" / "store" / sweep.KIND
        while thread.is_alive() and (not folder.exists() or len(list(folder.iterdir())) < 5):
            time.sleep(0.05)
        assert thread.is_alive() and len(list(folder.iterdir())) < 40  # in the middle of the sweep
        workers[0].send_signal(signal.SIGKILL)
        assert workers[0].wait(timeout=30) == -signal.SIGKILL
        thread.join(timeout=600)
        assert not thread.is_alive()
        assert result["points"] == 40 and len(result["rows"]) == 40
        assert all(row["reason"] is None and row["stability.compression.m"] >= 1 for row in result["rows"])
        assert result["computed"] + result["from_store"] == 40 and result["lost"] == 0
        again = sweep.run_sweep(data, tmp_path / "out", quiet=True)
        assert again["computed"] == 0 and again["rows"] == result["rows"]
    finally:
        for process in started:
            process.kill()
            process.wait()
