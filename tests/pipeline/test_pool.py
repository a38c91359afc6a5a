"""The process pool (reproduction/pool.py): forked or fresh-interpreter workers, results in order, errors raised or
left, jobs after their needs, no worker left behind after Ctrl-C."""

import os
import subprocess
import sys
import threading
import time
import warnings

import pytest

from reproduction import pool
from reproduction.errors import InputError
from tests.cli.test_interrupts import sigint_default


def square(x):
    return x * x


def fail_on_three(x):
    if x == 3:
        raise InputError("three is refused")
    return x * x


def pid_after(argument):
    seconds, path = argument
    time.sleep(seconds)
    with open(path, "a") as f:
        f.write(f"{os.getpid()}\n")
    return os.getpid()


def long_job(argument):
    """pid_after, its start marked in `path`.started (the test acts once every worker is inside a job)."""
    with open(argument[1] + ".started", "a") as f:
        f.write(f"{os.getpid()}\n")
    return pid_after(argument)


def wait_until_started(path, n: int, timeout: float = 60.0) -> None:
    marker = f"{path}.started"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(marker) and len(open(marker).read().split()) >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{n} workers did not start their jobs within {timeout} s")


#: The process that imported this module: a fresh worker imports it itself, a fork inherits its parent's import.
IMPORTED_IN = os.getpid()


def fresh_interpreter(_):
    """True in a worker that is a fresh interpreter, False in a fork of the process that imported this module."""
    return IMPORTED_IN == os.getpid()


@pytest.fixture(params=["fork", "fresh"])
def start(request, monkeypatch):
    """Each test with forked workers and with fresh interpreters (as under MPI)."""
    monkeypatch.setattr(pool, "forking", lambda: request.param == "fork")
    return request.param


def test_a_map_over_two_workers_gives_the_results_in_order_from_other_processes(start):
    kept = {}
    assert pool.parallel_map(square, list(range(7)), 2, "demo", on_result=kept.__setitem__, quiet=True) == \
        [k * k for k in range(7)]
    assert kept == {k: k * k for k in range(7)}
    pids = pool.parallel_map(pid_after, [(0.0, os.devnull)] * 4, 2, "demo", quiet=True)
    assert os.getpid() not in pids and len(set(pids)) <= 2


def test_an_error_in_a_worker_is_raised_with_its_type_and_what_finished_before_it_is_kept(start):
    kept = {}
    with pytest.raises(InputError, match="three is refused") as caught:
        pool.parallel_map(fail_on_three, [0, 1, 2, 3, 4], 2, "demo", on_result=kept.__setitem__, quiet=True)
    assert kept == {0: 0, 1: 1, 2: 4}
    assert isinstance(caught.value.__cause__, pool.WorkerTraceback) and "fail_on_three" in str(caught.value.__cause__)


def test_a_failed_job_is_left_to_the_caller_and_a_job_runs_after_its_needs(tmp_path, start):
    order = tmp_path / "order"
    jobs = [pool.Job("late", pid_after, (0.0, str(order)), needs=("slow",), cost=10.0),
            pool.Job("slow", pid_after, (1.0, str(order)), cost=1.0),
            pool.Job("bad", fail_on_three, 3, cost=5.0)]
    done = {job.key: job for job in pool.run_jobs(jobs, 2, "jobs")}
    assert done["bad"].error == "reproduction.errors.InputError: three is refused" and done["bad"].result is None
    assert done["late"].error is None and done["slow"].error is None
    assert [int(line) for line in order.read_text().split()] == [done["slow"].result, done["late"].result]


def test_a_lambda_cannot_go_to_a_worker(start):
    with pytest.raises(ValueError, match="not a module-level function"):
        pool.parallel_map(lambda x: x, [1, 2], 2, "demo", quiet=True)


def test_ctrl_c_stops_the_workers_at_once(tmp_path, start):
    """SIGINT to the parent during a map of long jobs: the parent ends within a few seconds and no worker is left."""
    script = ("import sys; sys.path.insert(0, %r); from reproduction import pool; from tests.pipeline.test_pool import "
              "long_job; pool.forking = lambda: %r; pool.parallel_map(long_job, [(60.0, %r)] * 2, 2, 'demo', "
              "quiet=True)" % (os.getcwd(), start == "fork", str(tmp_path / "pids")))
    parent = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True,
                              preexec_fn=sigint_default)
    wait_until_started(tmp_path / "pids", 2)
    children = subprocess.run(["pgrep", "-P", str(parent.pid)], capture_output=True, text=True).stdout.split()
    assert len(children) == 2
    parent.send_signal(2)
    start = time.perf_counter()
    parent.wait(timeout=20)
    assert time.perf_counter() - start < 10 and "KeyboardInterrupt" in parent.stderr.read()
    time.sleep(0.5)
    assert all(not os.path.exists(f"/proc/{pid}") for pid in children)


def test_the_workers_die_with_their_parent(tmp_path, start):
    """The parent killed outright (SIGKILL: no handler runs): its workers end too."""
    script = ("import sys; sys.path.insert(0, %r); from reproduction import pool; from tests.pipeline.test_pool import "
              "long_job; pool.forking = lambda: %r; pool.parallel_map(long_job, [(60.0, %r)] * 2, 2, 'demo', "
              "quiet=True)" % (os.getcwd(), start == "fork", str(tmp_path / "pids")))
    parent = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.DEVNULL)
    wait_until_started(tmp_path / "pids", 2)
    children = subprocess.run(["pgrep", "-P", str(parent.pid)], capture_output=True, text=True).stdout.split()
    assert len(children) == 2
    parent.kill()
    parent.wait(timeout=20)
    deadline = time.monotonic() + 10.0
    while any(os.path.exists(f"/proc/{pid}") for pid in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert all(not os.path.exists(f"/proc/{pid}") for pid in children)


def test_nothing_to_do_prints_nothing(capsys):
    assert pool.parallel_map(square, [], 2, "demo") == []
    assert pool.run_jobs([], 2, "demo", quiet=False) == []
    assert capsys.readouterr().err == ""


def test_the_workers_are_fresh_interpreters_while_this_process_runs_another_thread():
    """A fork of a multi-threaded process may deadlock (Python 3.12+ warns): with a second thread alive the pool
    starts fresh interpreters, and no DeprecationWarning is raised."""
    release = threading.Event()
    helper = threading.Thread(target=release.wait)
    helper.start()
    try:
        assert pool.threads() >= 2 and pool.start_method() == "spawn" and not pool.forking()
        with warnings.catch_warnings():
            warnings.simplefilter("error", DeprecationWarning)
            assert pool.parallel_map(fresh_interpreter, [0, 1, 2], 2, "demo", quiet=True) == [True] * 3
    finally:
        release.set()
        helper.join()


def test_the_workers_are_forks_of_a_single_threaded_process():
    """In a process of one thread (a fresh `python -c`), the workers are forks: they inherit the parent's imports."""
    script = ("import sys; sys.path.insert(0, %r); from reproduction import pool; from tests.pipeline.test_pool import "
              "fresh_interpreter; print(pool.threads(), pool.start_method(), "
              "pool.parallel_map(fresh_interpreter, [0, 1], 2, 'demo', quiet=True))" % os.getcwd())
    done = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", script], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split(maxsplit=2) == ["1", "fork", "[False, False]\n"]
