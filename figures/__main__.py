"""`python -m figures [name ...]`: regenerate the figures (all by default), timing each one.

The paper's figures are the modules fig03 ... fig13; the figures beyond the paper are the modules beyond_* and
viscous_* (the viscoelastic balloon); `claims`, last, computes what the paper's claims read beyond them (so that
`make archive` only reads).  The
run times go to figures/out/timings.json (read by the reproduction archive).  Ctrl-C stops at once with one line:
what the store kept stays, and the same command resumes from it.
"""

import importlib
import json
import pkgutil
import sys
import time

import figures
from figures.output import OUT
from reproduction import log
from reproduction.errors import ConvergenceError, InputError
from reproduction.files import atomic_write


def names() -> list[str]:
    found = [m.name for m in pkgutil.iter_modules(figures.__path__)]
    return sorted(n for n in found if n.startswith("fig")) + sorted(n for n in found if n.startswith("beyond_")) + \
        sorted(n for n in found if n.startswith("viscous_")) + [n for n in found if n == "claims"]


def main(argv: list[str]) -> int:
    log.configure("--verbose" in argv)  # one logging configuration: progress lines, no library logs
    argv = [a for a in argv if a != "--verbose"]
    known = names()
    wanted = [a for a in argv if not a.startswith("-")] or known
    unknown = set(wanted) - set(known)
    if unknown:
        print(f"error: unknown figure(s) {', '.join(sorted(unknown))}; have {', '.join(known)}", file=sys.stderr)
        return 2
    timings_path = OUT / "timings.json"
    timings = json.loads(timings_path.read_text()) if timings_path.exists() else {}
    for name in wanted:
        start = time.perf_counter()
        try:
            importlib.import_module(f"figures.{name}").main([a for a in argv if a.startswith("-")])
        except KeyboardInterrupt:
            print(f"interrupted in {name}: the results store ({OUT / 'store'}) keeps what finished; the same command "
                  "resumes from it", file=sys.stderr)
            return 130
        except (InputError, ConvergenceError) as err:
            print(f"error in {name}: {err}".replace("\n", " "), file=sys.stderr)
            return 2
        timings[name] = round(time.perf_counter() - start, 2)
        print(f"{name}: {timings[name]:.1f} s -> {OUT / name}.{{pdf,png,csv}}", flush=True)
        atomic_write(timings_path, lambda tmp: open(tmp, "w").write(json.dumps(timings, indent=1)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
