"""Impedance method: one critical stretch at 1e-8, and the whole Fig. 4 sweep (modes 1-11, 60 values of t^e).

Goal: the Fig. 4 sweep by fresh searches in under 10 s on the 2-core machine (traced: bench_trace, under 2 s).
Prints wall and CPU seconds (CPU time is what the code costs; wall time also shows how busy the other core was).
"""

import time

import numpy as np

from benchmarks.timing import best_time
from reproduction.physics import stability
from reproduction.scene import Geometry, Material


def _timed(function):
    wall, cpu = time.perf_counter(), time.process_time()
    result = function()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def main() -> None:
    material = Material()
    path = stability.loading_path(Geometry(1.0, 0.5), material, "P", 0.0, "compression")
    one = best_time(lambda: stability.first_roots([path], 2, xtol=1e-8), repeat=3)
    lam = stability.first_roots([path], 2, xtol=1e-8)[0]
    print(f"one root (t^e = 0.5, m = 2, xtol 1e-8): λ_i^c = {lam:.10f}  {one:.3f} s (best of 3)")

    tes = np.linspace(0.3, 0.95, 60)
    paths = [stability.loading_path(Geometry(1.0, te), material, "P", 0.0, "compression") for te in tes]
    (table, critical), wall, cpu = _timed(lambda: stability.marginal_sweep(paths, range(1, 12)))
    plateau = np.nanmax(table[tes <= 0.4], axis=1)
    print(f"Fig. 4 sweep, 60 t^e x modes 1-11: {wall:.2f} s wall, {cpu:.2f} s CPU (goal: < 10 s)")
    print(f"  critical modes: {''.join(str(m + 1) if m < 9 else '*' for m in critical)}  (* = m >= 10)")
    print(f"  plateau max_m λ_i^c for t^e <= 0.4: {plateau.min():.6f} .. {plateau.max():.6f}")


if __name__ == "__main__":
    main()
