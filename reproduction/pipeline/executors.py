"""Where the points of a sweep run: one interface, the local process pool by default or a Dask cluster.

`executor(scheduler, workers)` gives an `Executor`: `map(function, items, on_result)` calls `function(item)` for
every item, each in a worker process of its own (single-threaded: one point per process, one BLAS thread) and hands
each outcome to `on_result(index, result, error)` in this process as it finishes (`error` the last line of an
exception that escaped the function, else None).

* `scheduler=None`: the project's pool (`reproduction.pool`, no server), `workers` processes;
* `"tcp://HOST:PORT"`: a running Dask scheduler (`dask scheduler`, its workers `dask worker tcp://HOST:PORT`); it
  reschedules the point of a worker that dies; an address that does not answer is refused within `CONNECT_SECONDS`;
* `"local:N"`: a Dask `LocalCluster` of N single-threaded worker processes started here (the same path as a
  cluster, on this machine).

What a point costs in a worker beyond its own work (`tune`, the default): every point runs through `tuned_call`,
which first sets the C allocator (`tune_allocator`): Dask's nanny starts its workers with
`MALLOC_TRIM_THRESHOLD_=65536`, which also fixes glibc's mmap threshold at 128 KiB, so that every numpy temporary
above it is a fresh mmap with its page faults (a radial point took 1.5 times the CPU of the same point in a plain
process); and a Dask worker's statistical profiler (`WorkerSetup`: it samples the task's stack every 10 ms on the
worker's event loop, for a dashboard the sweep does not use) is stopped.  A sweep in this process itself (one
worker or one point) leaves this process's allocator as it is.

`distributed` is imported only on the Dask paths.
"""

from __future__ import annotations

import ctypes
import re
from dataclasses import dataclass
from typing import Any, Callable

from reproduction import pool
from reproduction.errors import InputError

__all__ = ["CONNECT_SECONDS", "MMAP_THRESHOLD", "WorkerSetup", "Executor", "LocalExecutor", "DaskExecutor", "executor",
           "Task", "tune_allocator", "tuned_call"]

#: How long a scheduler address may take to answer before it is refused.
CONNECT_SECONDS = 5.0
#: glibc's mmap threshold in a worker: the most its dynamic threshold reaches on 64-bit (DEFAULT_MMAP_THRESHOLD_MAX)
MMAP_THRESHOLD = 32 << 20
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's mallopt parameters (malloc.h)
OnResult = Callable[[int, Any, "str | None"], None]
_TUNED: list[bool] = []


def tune_allocator() -> bool:
    """Set this process's glibc allocator once: allocations below `MMAP_THRESHOLD` from the heap, memory above
    twice that given back to the system (what glibc's dynamic thresholds reach, and what Dask's nanny turns off).
    Returns whether it is set (False where the C library has no `mallopt`, such as musl or macOS: left as is)."""
    if not _TUNED:
        try:
            mallopt = ctypes.CDLL(None).mallopt
            _TUNED.append(bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)
                               and mallopt(M_TRIM_THRESHOLD, 2 * MMAP_THRESHOLD)))
        except (OSError, AttributeError):
            _TUNED.append(False)
    return _TUNED[0]


@dataclass(frozen=True)
class Task:
    """function(item), as a worker's task (a class, not a tuple: Dask reads a tuple with a callable first as a task
    of its graph and would call the function before `tuned_call` sees it)."""

    function: Callable
    item: Any


def tuned_call(task: Task) -> Any:
    """task.function(task.item), in a process whose allocator `tune_allocator` has set (a worker's task)."""
    tune_allocator()
    return task.function(task.item)


class WorkerSetup:
    """What a Dask worker plugin does on every worker, those that join later too (`DaskExecutor` registers it as a
    `distributed.WorkerPlugin`): stops the worker's statistical profiler, which holds the GIL every 10 ms to sample
    the running point's stack."""

    name = "reproduction-sweep"

    def setup(self, worker) -> None:
        for key in ("profile", "profile-cycle"):
            callback = worker.periodic_callbacks.pop(key, None)
            if callback is not None:
                callback.stop()


class Executor:
    """The interface: `workers` (how many points run at once), `dashboard` (an address or None), `map`, `close`;
    `tune` (True): each item runs through `tuned_call`."""

    workers: int = 1
    dashboard: str | None = None
    tune: bool = True

    def task(self, function: Callable, item: Any) -> tuple[Callable, Any]:
        """(what a worker calls, its argument) for function(item)."""
        return (tuned_call, Task(function, item)) if self.tune else (function, item)

    def map(self, function: Callable, items: list, on_result: OnResult) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def close(self) -> None:
        """Release what the executor started (nothing for the local pool)."""

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class LocalExecutor(Executor):
    """The local process pool (`pool.run_jobs`): `workers` processes, in this process if one."""

    def __init__(self, workers: int, tune: bool = True):
        self.workers, self.tune = max(1, int(workers)), tune

    def map(self, function: Callable, items: list, on_result: OnResult) -> None:
        here = self.workers == 1 or len(items) == 1  # `pool.run_jobs` runs in this process: its allocator left alone
        jobs = [pool.Job(str(k), *(function, item) if here else self.task(function, item))
                for k, item in enumerate(items)]
        pool.run_jobs(jobs, self.workers, "sweep", quiet=True,
                 on_result=lambda job: on_result(int(job.key), job.result, job.error))


class DaskExecutor(Executor):
    """A Dask `distributed.Client` on a scheduler's address, or on a `LocalCluster` of `local` workers."""

    def __init__(self, address: str | None = None, local: int | None = None, tune: bool = True):
        import distributed  # the Dask path only

        self._distributed, self._cluster, self.tune = distributed, None, tune
        try:
            if local is not None:
                self._cluster = distributed.LocalCluster(n_workers=local, threads_per_worker=1, processes=True,
                                                         dashboard_address=":0", silence_logs=40)
                address = self._cluster.scheduler_address
            self.client = distributed.Client(address, timeout=CONNECT_SECONDS, set_as_default=False)
        except (OSError, TimeoutError) as err:
            self.close()
            raise InputError(f"--scheduler {address}: no Dask scheduler answers there within {CONNECT_SECONDS:g} s "
                             f"({str(err).splitlines()[0][:120]})") from None
        if tune:
            # a WorkerPlugin subclass (newer distributed refuses duck-typed plugins); `register_plugin` from
            # distributed 2023.9 (Debian 13), `register_worker_plugin` before (Debian 12)
            plugin = type("SweepWorkerSetup", (WorkerSetup, distributed.WorkerPlugin), {})()
            register = getattr(self.client, "register_plugin", None) or self.client.register_worker_plugin
            register(plugin)
        info = self.client.scheduler_info()
        self.workers = max(1, len(info.get("workers", {})))
        self.dashboard = self.client.dashboard_link if "dashboard" in info.get("services", {}) else None

    def map(self, function: Callable, items: list, on_result: OnResult) -> None:
        futures = {self.client.submit(*self.task(function, item), pure=False): k for k, item in enumerate(items)}
        try:
            for future in self._distributed.as_completed(list(futures), loop=self.client.loop):
                k = futures[future]
                if future.status == "finished":
                    on_result(k, future.result(), None)
                else:  # an error in the point, a point that killed its workers (KilledWorker), or cancelled
                    err = future.exception() if future.status == "error" else None
                    text = f"{type(err).__name__}: {err}" if err is not None else f"the point was {future.status}"
                    on_result(k, None, (text.splitlines() or [""])[0])
                future.release()
        except BaseException:
            self.client.cancel(list(futures))
            raise

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            client.close()
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def executor(scheduler: str | None, workers: int, tune: bool = True) -> Executor:
    """The executor of `--scheduler` (None: the local pool of `workers` processes; "tcp://HOST:PORT"; "local:N");
    `tune=False` leaves the workers' allocator as their start left it (a benchmark's "before")."""
    if scheduler is None:
        return LocalExecutor(workers, tune)
    match = re.fullmatch(r"local:(\d+)", scheduler)
    if match:
        n = int(match[1])
        if not 1 <= n <= 256:
            raise InputError(f"--scheduler {scheduler}: a local cluster has 1 to 256 workers")
        return DaskExecutor(local=n, tune=tune)
    if scheduler.startswith("local"):
        raise InputError(f"--scheduler {scheduler}: write local:N with N the number of workers (local:2)")
    if not re.fullmatch(r"(tcp|tls|inproc|ucx)://[^\s/]+(:\d+)?/?", scheduler):
        raise InputError(f"--scheduler {scheduler}: expected tcp://HOST:PORT (a running Dask scheduler) or local:N")
    return DaskExecutor(address=scheduler, tune=tune)
