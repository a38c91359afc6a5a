"""Independent finite-element computations run side by side, one process per core, each filling the results store.

The post-buckling branches of a figure, the critical modes they start from and the detections are independent
problems: on the project's two cores two processes halve the wall time of a figure (a branch is a sequence of
factorisations that one process cannot share out: MPI over two ranks was slower than one rank at these sizes,
docs/fem.md).  `run(jobs, store_root, workers)` hands the jobs to `workers` processes as they become free, each
job once its `needs` (the jobs it reads from the store) are done; a job computes its result into the store
(`reproduction.studies.postbuckling.compute_job`), from which the caller then reads it as a store hit.

The workers are fresh interpreters (`python -m reproduction.studies.pool`), not forks: the parent has
initialised MPI, which a forked child must not inherit, and they get the parent's Python environment, without what
MPI_Init put into the C environment (so each is an MPI singleton of its own).  A worker reads one JSON job per line
on stdin and answers with one line on stdout, marked (the libraries may print there too).  A job that fails in a
worker is reported on stderr and left to the caller, which computes it itself and fails there, with the whole
error, if it fails again.
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field

from reproduction.progress import Progress

#: The mark of a worker's answer line on its stdout.
MARK = "@@side-by-side "


@dataclass
class Job:
    """One computation: `spec` (plain data for `postbuckling.compute_job`), a `key` naming it, the keys of the jobs
    it `needs`, and a `cost` estimate (larger first, so that the long jobs do not come last)."""

    key: str
    spec: dict
    needs: tuple[str, ...] = ()
    cost: float = 1.0
    seconds: float | None = field(default=None, compare=False)
    error: str | None = field(default=None, compare=False)


def run(jobs: list[Job], store_root: str, workers: int, label: str = "side by side", quiet: bool = True) -> list[Job]:
    """Run the jobs in `workers` worker processes (in the order of their cost, each after its needs), with a
    progress line per finished job unless quiet.  Returns the jobs with their seconds (or error) filled in."""
    if not jobs:
        return jobs
    pending = sorted(jobs, key=lambda j: -j.cost)
    done: set[str] = set()
    lock = threading.Condition()
    stream = io.StringIO() if quiet else None

    def take() -> Job | None:
        with lock:
            while True:
                if not pending:
                    return None
                ready = [j for j in pending if all(n in done for n in j.needs)]
                if ready:
                    pending.remove(ready[0])
                    return ready[0]
                lock.wait()

    def finish(job: Job) -> None:
        with lock:
            done.add(job.key)
            lock.notify_all()

    with Progress(len(jobs), label, stream=stream) as bar:
        def serve() -> None:
            worker = _start(store_root)
            try:
                while (job := take()) is not None:
                    start = time.perf_counter()
                    try:
                        answer = _ask(worker, job)
                    except OSError as err:  # the worker died: this job and the rest go to another or the caller
                        job.error = f"worker lost ({err})"
                        finish(job)
                        break
                    job.seconds = time.perf_counter() - start
                    job.error = None if answer.get("ok") else answer.get("error", "failed")
                    if job.error:
                        print(f"warning: {label}: {job.key}: {job.error}; left to the caller", file=sys.stderr,
                              flush=True)
                    finish(job)
                    bar.step(f"{job.key} {job.seconds:.0f} s")
            finally:
                _stop(worker)

        threads = [threading.Thread(target=serve, daemon=True) for _ in range(min(workers, len(jobs)))]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    return jobs


def _start(store_root: str) -> subprocess.Popen:
    env = dict(os.environ, OMP_NUM_THREADS="1")  # Python's copy: without the parent's MPI_Init additions
    return subprocess.Popen([sys.executable, "-m", "reproduction.studies.pool", store_root], env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)


def _ask(worker: subprocess.Popen, job: Job) -> dict:
    worker.stdin.write(json.dumps({"key": job.key, "spec": job.spec}) + "\n")
    worker.stdin.flush()
    for line in worker.stdout:
        if line.startswith(MARK):
            return json.loads(line[len(MARK):])
    raise OSError(f"worker exited with code {worker.wait()}")


def _stop(worker: subprocess.Popen) -> None:
    try:
        worker.stdin.close()
        worker.wait(timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        worker.kill()


def _serve(store_root: str) -> None:
    """The worker: compute each job read from stdin into the store at `store_root`, answer on stdout."""
    from reproduction.studies.postbuckling import compute_job
    from reproduction.store import Store

    store = Store(store_root)
    answers = sys.stdout
    sys.stdout = sys.stderr  # anything else printed goes to stderr, not into the answers
    for line in sys.stdin:
        job = json.loads(line)
        try:
            compute_job(job["spec"], store)
            answer = {"key": job["key"], "ok": True}
        except Exception as err:  # noqa: BLE001 -- reported to the caller, which computes the job itself
            last = traceback.format_exception_only(type(err), err)[-1].strip()
            answer = {"key": job["key"], "ok": False, "error": last}
        answers.write(MARK + json.dumps(answer) + "\n")
        answers.flush()


if __name__ == "__main__":
    _serve(sys.argv[1])
