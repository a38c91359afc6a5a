"""The project's one process pool: independent computations side by side, one worker process per core.

The stability batches of many scenes and the finite-element jobs of a figure (post-buckling branches, critical
modes, detections) are independent; on two cores two processes halve their wall time (a branch is a sequence of
factorisations that one process cannot share out: MPI over two ranks was slower than one rank at these sizes,
docs/fem.md).  A job names an importable function, "package.module:function", and its argument (plain picklable
data); `run_jobs(jobs, workers)` hands the jobs to the workers as they become free, the costliest first, each once the
jobs it `needs` are done; `parallel_map(function, items, workers)` is [function(item) for item in items] over them.

A worker is a fork of this process where that is safe, and a fresh interpreter (running `serve`, `SERVE`,
the "spawn" start method) where it is not: where this process has initialised MPI (the finite elements load
mpi4py), which a forked child must not inherit, and where it runs more than one thread (a thread of the parent
may hold a lock at the fork that the child then waits for forever; Python 3.12 and later warn of it): the
fresh one gets the parent's Python environment (its `sys.path` too) without what MPI_Init put into the C
environment (so each worker is an MPI singleton of its own).  A fork starts at once, a fresh interpreter in about
a second (its imports: that is +36% of the wall time of a five-wall stability batch).  Either reads one pickled
(function, argument) at a time on a pipe and answers (ok, result or error) on another; what the libraries print
goes to stderr.  Ctrl-C or an error the caller does not leave to itself stops the workers at once; they ignore
SIGINT (the parent handles it) and die with the parent (Linux `PR_SET_PDEATHSIG`).
"""

from __future__ import annotations

import ctypes
import importlib
import io
import os
import pickle
import queue
import signal
import struct
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from reproduction import log
from reproduction.progress import Progress

#: The folder holding the `reproduction` package, on the workers' path.
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: What a fresh worker runs, its arguments the write end of its answers and the parent's pid (not `python -m
#: reproduction.pool`: the package `reproduction` imports this module before runpy would run it as `__main__`).
SERVE = "import sys; from reproduction.pool import serve; serve(0, int(sys.argv[1]), int(sys.argv[2]))"


@dataclass
class Job:
    """One computation: `function` (a callable of a module, or its "module:function" name) applied to `argument`,
    a `key` naming it, the keys of the jobs it `needs`, a `cost` estimate (larger first, so that the long jobs do
    not come last) and a `note` for its progress line.  `run` fills in `result`, `seconds` and `error` (the last
    line of the worker's exception, None if it succeeded)."""

    key: str
    function: Callable | str
    argument: Any = None
    needs: tuple[str, ...] = ()
    cost: float = 1.0
    note: str = ""
    result: Any = field(default=None, compare=False, repr=False)
    seconds: float | None = field(default=None, compare=False)
    error: str | None = field(default=None, compare=False)
    exception: BaseException | None = field(default=None, compare=False, repr=False)


class WorkerTraceback(Exception):
    """The traceback of an exception raised in a worker (the cause of the exception raised again here)."""


def threads() -> int:
    """The threads of this process: the system's count (Linux /proc/self/task, native threads of libraries
    included), else those Python started."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return threading.active_count()


def start_method() -> str:
    """How the workers start: "fork" (at once) where this process has not initialised MPI (mpi4py.MPI loaded)
    and runs one thread, else "spawn" (a fresh interpreter, about a second)."""
    return "fork" if "mpi4py.MPI" not in sys.modules and threads() == 1 else "spawn"


def forking() -> bool:
    """Whether the workers are forks of this process (`start_method`)."""
    return start_method() == "fork"


def reference(function: Callable | str, fork: bool = False) -> str:
    """"module:qualname" of a module-level function, by which a worker imports it (in a fresh interpreter a
    function of a module run as `python -m` is named by that module)."""
    if isinstance(function, str):
        return function
    module = function.__module__
    if module == "__main__" and not fork:
        spec = getattr(sys.modules["__main__"], "__spec__", None)
        if spec is None or not spec.name:
            raise ValueError(f"{function.__qualname__} is defined in a script: a worker cannot import it (run the "
                             "script as a module, `python -m`)")
        module = spec.name
    if "<" in function.__qualname__:
        raise ValueError(f"{function.__qualname__} is not a module-level function: a worker cannot import it")
    return f"{module}:{function.__qualname__}"


def call(function: Callable | str, argument: Any) -> Any:
    """function(argument), the function imported first if given by its name."""
    if isinstance(function, str):
        module, _, name = function.partition(":")
        target: Any = importlib.import_module(module)
        for part in name.split("."):
            target = getattr(target, part)
        function = target
    return function(argument)


def run_jobs(jobs: list[Job], workers: int, label: str, quiet: bool = True, raise_errors: bool = False,
        on_result: Callable[[Job], None] | None = None) -> list[Job]:
    """Run the jobs in `workers` worker processes (in this process if one, or one job), the costliest first, each
    after its needs, with a progress line per finished job unless quiet, and `on_result(job)` as each finishes.
    A failed job: with `raise_errors` its exception is raised again here (the workers stopped at once); else it is
    reported on stderr and left with its `error` (the jobs that need it still run).  Returns the jobs."""
    if not jobs:
        return jobs
    with Progress(len(jobs), label, stream=io.StringIO() if quiet else None) as bar:
        def finished(job: Job) -> None:
            if job.exception is not None:
                if raise_errors:
                    raise job.exception
                log.get(__name__).warning(f"{label}: {job.key}: {job.error}; left to the caller")
            if on_result is not None:
                on_result(job)
            bar.step(job.note or f"{job.key} {job.seconds or 0.0:.0f} s")

        _execute(jobs, workers, finished)
    return jobs


def parallel_map(function: Callable, items: list, workers: int, label: str, notes: list[str] | None = None,
                 on_result: Callable[[int, Any], None] | None = None, quiet: bool = False) -> list:
    """[function(item) for item in items] over `workers` processes (in this process if 1), `function` a module-level
    function, with a progress line per item and `on_result(index, result)` for each in the order of the items.  An
    error stops the workers at once and is raised here (what on_result was given stays)."""
    if not items:
        return []
    notes = notes or [""] * len(items)
    jobs = [Job(str(k), function, item, note=note) for k, (item, note) in enumerate(zip(items, notes))]
    ready: dict[int, Job] = {}
    with Progress(len(items), label, stream=io.StringIO() if quiet else None) as bar:
        def in_order(job: Job) -> None:
            ready[int(job.key)] = job
            while bar.count in ready:
                done = ready.pop(bar.count)
                if done.exception is not None:
                    raise done.exception
                if on_result is not None:
                    on_result(bar.count, done.result)
                bar.step(done.note)

        _execute(jobs, workers, in_order)
    return [job.result for job in jobs]


# --- running the jobs ------------------------------------------------------------------------------------------
def _execute(jobs: list[Job], workers: int, finished: Callable[[Job], None]) -> None:
    """Each job computed (its result, seconds, error and exception set) and handed to `finished(job)` in this
    thread, which may raise to stop the rest; in this process if `workers` <= 1 or there is one job."""
    if not jobs:
        return
    pending = sorted(jobs, key=lambda j: -j.cost)  # stable: equal costs keep their order
    if workers <= 1 or len(jobs) == 1:
        done: set[str] = set()
        while pending:
            job = next((j for j in pending if all(n in done for n in j.needs)), pending[0])
            pending.remove(job)
            start = time.perf_counter()
            try:
                job.result = call(job.function, job.argument)
            except Exception as err:  # noqa: BLE001 -- handed to `finished`, which raises it or leaves it
                _failed(job, err)
            job.seconds = time.perf_counter() - start
            done.add(job.key)
            finished(job)
        return
    _side_by_side(pending, min(workers, len(jobs)), finished)


def _failed(job: Job, err: BaseException, remote: str | None = None) -> None:
    job.exception = err
    job.error = traceback.format_exception_only(type(err), err)[-1].strip()
    if remote:
        err.__cause__ = WorkerTraceback(remote)


def _side_by_side(pending: list[Job], workers: int, finished: Callable[[Job], None]) -> None:
    """The jobs over `workers` fresh interpreters: a thread per worker takes the next ready job and waits for its
    answer; this thread hands each finished job on, and stops every worker at once if that raises (or on Ctrl-C)."""
    done: set[str] = set()
    lock = threading.Condition()
    answers: queue.Queue = queue.Queue()
    stopping = threading.Event()
    left, running = [len(pending)], [0]
    fork = forking()
    names = {id(job): reference(job.function, fork) for job in pending}  # checked here: each importable by a worker

    def take() -> Job | None:
        with lock:
            while not stopping.is_set():
                if not pending:
                    return None
                # a job whose needs are done, or, with nothing running, the first (it needs what is not a job)
                ready = [j for j in pending if all(n in done for n in j.needs)] or ([] if running[0] else pending)
                if ready:
                    pending.remove(ready[0])
                    running[0] += 1
                    return ready[0]
                lock.wait(0.5)
            return None

    def serve(worker: _Worker) -> None:
        try:
            while (job := take()) is not None:
                start = time.perf_counter()
                try:
                    ok, value, remote = worker.ask(names[id(job)], job.argument)
                except (OSError, EOFError, pickle.PickleError) as err:  # the worker is gone: the others go on
                    _failed(job, ChildProcessError(f"worker lost ({err})"))
                    ok = None
                if ok:
                    job.result = value
                elif ok is not None:
                    _failed(job, value, remote)
                job.seconds = time.perf_counter() - start
                with lock:
                    done.add(job.key)
                    running[0] -= 1
                    lock.notify_all()
                answers.put(job)
                if ok is None:
                    break
        finally:
            answers.put(None)  # this worker is done

    started = [_Worker(fork) for _ in range(workers)]
    threads = [threading.Thread(target=serve, args=(w,), daemon=True) for w in started]
    try:
        for thread in threads:
            thread.start()
        serving = len(threads)
        while serving and left[0]:
            try:
                job = answers.get(timeout=0.5)
            except queue.Empty:
                continue
            if job is None:
                serving -= 1
                continue
            left[0] -= 1
            finished(job)
        if left[0]:  # every worker was lost
            for job in list(pending):
                _failed(job, ChildProcessError("not run: the workers were lost"))
                pending.remove(job)
                finished(job)
    except BaseException:
        stopping.set()
        for worker in started:
            worker.kill()
        raise
    finally:
        stopping.set()
        with lock:
            lock.notify_all()
        for worker in started:
            worker.stop()
        for thread in threads:  # gone before the next pool looks at how many threads this process runs
            if thread.is_alive():
                thread.join(timeout=1.0)


class _Worker:
    """A worker process running `serve`: a fork of this process where that is safe (no MPI initialised here), else
    a fresh interpreter; pickled requests on one pipe, pickled answers on another."""

    #: the parent's ends of the pipes of the workers alive (a forked worker closes them: a copy held by another
    #: worker would keep a pipe open after the parent closed it)
    parent_ends: set[int] = set()

    def __init__(self, fork: bool):
        answers_read, answers_write = os.pipe()
        if fork:
            requests_read, requests_write = os.pipe()
            pid = os.fork()
            if pid == 0:  # the child: serve, and never return into the parent's code
                code = 1
                try:
                    for fd in _Worker.parent_ends | {answers_read, requests_write}:
                        os.close(fd)
                    serve(requests_read, answers_write, os.getppid())
                    code = 0
                except BaseException:  # noqa: BLE001 -- a forked child must end here
                    traceback.print_exc()
                finally:
                    os._exit(code)
            os.close(requests_read)
            self.pid, self.requests = pid, os.fdopen(requests_write, "wb")
        else:
            # Python's copy of the environment: without the parent's MPI_Init additions
            env = dict(os.environ, OMP_NUM_THREADS="1",
                       PYTHONPATH=os.pathsep.join([ROOT, *filter(None, [os.environ.get("PYTHONPATH")])]))
            process = subprocess.Popen([sys.executable, "-c", SERVE, str(answers_write), str(os.getpid())], env=env,
                                       stdin=subprocess.PIPE, pass_fds=(answers_write,))
            self.pid, self.requests, self.process = process.pid, process.stdin, process
        os.close(answers_write)
        self.answers = os.fdopen(answers_read, "rb")
        self.ends = {self.requests.fileno(), answers_read}
        _Worker.parent_ends |= self.ends
        self.returncode = None
        _send(self.requests, list(sys.path))

    def ask(self, function: str, argument) -> tuple[bool, Any, str | None]:
        _send(self.requests, (function, argument))
        return _receive(self.answers)

    def _wait(self, block: bool) -> bool:
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, 0 if block else os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode is not None

    def kill(self) -> None:
        if not self._wait(block=False):
            os.kill(self.pid, signal.SIGKILL)

    def stop(self) -> None:
        """Close its requests (it ends when it has read them all) and reap it, killed if it takes a minute."""
        _Worker.parent_ends -= self.ends
        try:
            self.requests.close()
        except OSError:
            pass
        deadline = time.monotonic() + 60.0
        while not self._wait(block=False) and time.monotonic() < deadline:
            time.sleep(0.01)
        if self.returncode is None:
            os.kill(self.pid, signal.SIGKILL)
            self._wait(block=True)
        self.answers.close()


def _send(stream, value) -> None:
    data = pickle.dumps(value)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def _receive(stream):
    head = stream.read(8)
    if len(head) < 8:
        raise EOFError("the worker exited")
    (size,) = struct.unpack("<Q", head)
    data = stream.read(size)
    if len(data) < size:
        raise EOFError("the worker exited")
    return pickle.loads(data)


def _die_with_parent(parent: int) -> None:
    """Receive SIGTERM when the parent dies (Linux), ignore SIGINT (the parent handles it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # the parent died before the call
        sys.exit(1)


def serve(requests_fd: int, answers_fd: int, parent: int) -> None:
    """The worker: set up like the parent (its `sys.path`), then compute each request read on `requests_fd` and
    answer on `answers_fd` (True, result, None) or (False, exception, traceback)."""
    _die_with_parent(parent)
    requests = os.fdopen(requests_fd, "rb")
    answers = os.fdopen(answers_fd, "wb")
    os.dup2(2, 1)  # whatever the libraries print goes to stderr
    sys.stdout = sys.stderr
    sys.path[:] = _receive(requests)
    while True:
        try:
            function, argument = _receive(requests)
        except EOFError:
            return
        try:
            answer = (True, call(function, argument), None)
            data = pickle.dumps(answer)
        except Exception as err:  # noqa: BLE001 -- sent to the parent, which raises it or leaves it
            remote = traceback.format_exc()
            try:
                data = pickle.dumps((False, err, remote))
            except Exception:  # noqa: BLE001 -- an exception that does not pickle goes as its text
                data = pickle.dumps((False, RuntimeError(traceback.format_exception_only(type(err), err)[-1].strip()),
                                     remote))
        answers.write(struct.pack("<Q", len(data)) + data)
        answers.flush()

