"""`python -m figures [figNN ...]`: regenerate the figures (all by default), timing each one."""

import importlib
import pkgutil
import sys
import time
from pathlib import Path

import figures
from figures.output import OUT


def main(argv: list[str]) -> int:
    names = sorted(m.name for m in pkgutil.iter_modules(figures.__path__) if m.name.startswith("fig"))
    wanted = [a for a in argv if not a.startswith("-")] or names
    unknown = set(wanted) - set(names)
    if unknown:
        print(f"error: unknown figure(s) {', '.join(sorted(unknown))}; have {', '.join(names)}", file=sys.stderr)
        return 2
    for name in wanted:
        start = time.perf_counter()
        importlib.import_module(f"figures.{name}").main()
        print(f"{name}: {time.perf_counter() - start:.1f} s -> {OUT / name}.{{pdf,png,csv}}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
