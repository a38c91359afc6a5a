"""`python -m figures [figNN ...]`: regenerate the figures (all by default), timing each one.

The run times go to figures/out/timings.json (read by the reproduction archive).
"""

import importlib
import json
import pkgutil
import sys
import time

import figures
from figures.output import OUT
from reproduction.files import atomic_write


def main(argv: list[str]) -> int:
    names = sorted(m.name for m in pkgutil.iter_modules(figures.__path__) if m.name.startswith("fig"))
    wanted = [a for a in argv if a.startswith("fig")] or names
    unknown = set(wanted) - set(names)
    if unknown:
        print(f"error: unknown figure(s) {', '.join(sorted(unknown))}; have {', '.join(names)}", file=sys.stderr)
        return 2
    timings_path = OUT / "timings.json"
    timings = json.loads(timings_path.read_text()) if timings_path.exists() else {}
    for name in wanted:
        start = time.perf_counter()
        importlib.import_module(f"figures.{name}").main()
        timings[name] = round(time.perf_counter() - start, 2)
        print(f"{name}: {timings[name]:.1f} s -> {OUT / name}.{{pdf,png,csv}}", flush=True)
        atomic_write(timings_path, lambda tmp: open(tmp, "w").write(json.dumps(timings, indent=1)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
