"""Command line: `python -m reproduction <command> ... [--json]`.

Every command is a thin front-end: it builds a Scene from its flags (what a flag does not set keeps the scene's
default, `reproduction.scene`) and asks the pipeline (`reproduction.pipeline`) for one answer.  `run SCENE.toml`
asks for everything the scene file lists.  Each command is registered with `@command(name, help, arguments)`
(`reproduction.cli.flags`): `arguments(parser)` declares its flags and the decorated `run(args) -> dict` returns
the answer as plain data.  Under `--json` that dict is printed as one JSON object (NaN and infinity are refused: a
number that is not found is null, with a reason beside it); otherwise as `key: value` lines.  Bad input exits with
code 2 and one line on stderr; Ctrl-C exits with code 130 and one line saying what was kept, from the first moment
(while numpy and scipy load: `reproduction.interrupt`).  Flags use the paper's dimensionless quantities (P̄, V̄,
t^d, t^e, mu^e/mu^d).

The commands, by concern: `radial` (fundamental, snap), `stability` (critical, marginal, trace, design), `fem`
(detect, which-branch, postbuckling), `scene_file` (run); `flags` holds what they share.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from reproduction import interrupt, log

# each registers its commands, in the order `--help` lists them
from reproduction.cli import fem, radial, scene_file, stability  # noqa: F401
from reproduction.cli.flags import COMMANDS, Parser
from reproduction.errors import ConvergenceError, InputError
from reproduction.pipeline.report import ROUND_OFF
from reproduction.version import __version__


# --- the program -------------------------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="python -m reproduction", description=__doc__.splitlines()[0])
    # the package `reproduction` (the top layer) is loaded before any of its subpackages: read, not imported
    parser.add_argument("--version", action="version", version=f"reproduction {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name, (help, arguments, _) in COMMANDS.items():
        p = sub.add_parser(name, help=help)
        arguments(p)
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
        p.add_argument("--verbose", action="store_true", help="also show refused steps, retries and libraries' logs")
    return parser


def _number(v: float) -> str:
    return "0" if abs(v) < ROUND_OFF else f"{v:.10g}"


def _rounded(x):
    """`x` with every float below ROUND_OFF in magnitude, in any nesting of dicts and lists, made 0.0."""
    if isinstance(x, float):
        return 0.0 if abs(x) < ROUND_OFF else x
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    return [_rounded(v) for v in x] if isinstance(x, list) else x


def _print_plain(data: dict) -> None:
    for key, value in data.items():
        if isinstance(value, list) and not any(isinstance(item, (dict, list)) for item in value):
            print(f"{key}: [{', '.join(_number(v) if isinstance(v, float) else str(v) for v in value)}]")
        elif isinstance(value, list):
            print(f"{key}:")
            for item in value:
                print("  - " + ", ".join(f"{k}={_number(v)}" if isinstance(v, float) else f"{k}={v}"
                                         for k, v in item.items())
                      if isinstance(item, dict) else f"  - {item}")
        else:
            print(f"{key}: {_number(value)}" if isinstance(value, float) else f"{key}: {_rounded(value)}")


def main(argv: list[str] | None = None) -> int:
    try:
        interrupt.restore()  # from here a Ctrl-C is a KeyboardInterrupt, answered below with what was kept
        args = build_parser().parse_args(argv)
        log.configure(args.verbose)
        data = COMMANDS[args.command][2](args)
        try:
            text = json.dumps(data, allow_nan=False) if args.json else None
        except ValueError:
            raise ConvergenceError("the answer holds a number that is not finite (a solver failed silently)") from None
    except (InputError, ConvergenceError) as err:
        print(f"error: {err}".replace("\n", " "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return _interrupted()
    try:
        if args.json:
            print(text)
        else:
            _print_plain(data)
        sys.stdout.flush()
    except KeyboardInterrupt:
        return _interrupted()
    except BrokenPipeError:  # `... | head`: the reader left; nothing more to say, and nothing to say it to
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    return 0


def _interrupted() -> int:
    print("interrupted: finished results are kept in the store (with --out); the same command resumes from them",
          file=sys.stderr)
    return 130
