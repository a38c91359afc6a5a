"""Wall-clock timing with repeats: the best of several runs, so a busy second core distorts less."""

import time


def best_time(function, repeat: int = 5, number: int = 1) -> float:
    """Seconds per call of `function()`, the best over `repeat` batches of `number` calls."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            function()
        best = min(best, (time.perf_counter() - start) / number)
    return best
