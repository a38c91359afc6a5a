"""Progress lines for long runs: one line per step with the elapsed time and an ETA (on stderr)."""

from __future__ import annotations

import sys
import time


class Progress:
    """`with Progress(total, "fig04 sweep") as bar: ... bar.step("t^e=0.45")` prints
    `fig04 sweep  12/60  20%  elapsed 3.1 s  ETA 12.4 s  t^e=0.45`.

    Steps of unequal cost (the impedance integration of mode m costs about m times that of m = 1) pass their `work`
    to `step` and the total work to the constructor, so that the ETA follows the work, not the count."""

    def __init__(self, total: int | None, label: str, stream=None, done: int = 0, work: float | None = None):
        """`done`: steps already made (a resumed run), counted in the total but not in the ETA's rate."""
        self.total, self.label, self.count, self._done = total, label, done, done
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.work_total = work
        self.work_done = 0.0

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        elapsed = time.perf_counter() - self.start
        print(f"{self.label}  done {self.count} in {elapsed:.1f} s", file=self.stream, flush=True)

    def step(self, note: str = "", work: float = 1.0) -> None:
        self.count += 1
        self.work_done += work
        elapsed = time.perf_counter() - self.start
        if self.total:
            if self.work_total:
                eta = elapsed / max(self.work_done, 1e-12) * max(self.work_total - self.work_done, 0.0)
            else:
                eta = elapsed / max(self.count - self._done, 1) * (self.total - self.count)
            head = (f"{self.count}/{self.total} {100 * self.count / self.total:3.0f}%  elapsed {elapsed:.1f} s  "
                    f"ETA {eta:.1f} s")
        else:
            head = f"{self.count}  elapsed {elapsed:.1f} s"
        print(f"{self.label}  {head}  {note}".rstrip(), file=self.stream, flush=True)
