"""Command line: `python -m reproduction <command> ... [--json]`.

Each command is registered with `@command(name, help, arguments)`: `arguments(parser)` declares its flags
and the decorated `run(args) -> dict` computes the answer as plain data.  Under `--json` that dict is printed
as one JSON object; otherwise as `key: value` lines.  Bad input exits with code 2 and one line on stderr.
Flags use the paper's dimensionless quantities (P̄, V̄, t^d, t^e, mu^e/mu^d).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Callable

from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import Geometry, Material

COMMANDS: dict[str, tuple[str, Callable, Callable]] = {}


def command(name: str, help: str, arguments: Callable[[argparse.ArgumentParser], None]):
    def register(run: Callable[[argparse.Namespace], dict]):
        COMMANDS[name] = (help, arguments, run)
        return run
    return register


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2, as for every bad input
        raise InputError(f"{self.prog}: {message}")


def _gent(text: str) -> float:
    if text.lower() in ("inf", "neo-hookean"):
        return math.inf
    return float(text)


def balloon_arguments(p: argparse.ArgumentParser) -> None:
    """Geometry and material flags shared by every command."""
    p.add_argument("--td", type=float, required=True, help="t^d = R_i/R_m of the DE layer (1: elastic monolayer)")
    p.add_argument("--te", type=float, required=True, help="t^e = R_m/R_o of the elastic layer (1: DE monolayer)")
    p.add_argument("--mu-ratio", type=float, default=1.0, help="mu^e/mu^d (default 1)")
    p.add_argument("--gent", type=_gent, default=97.2, help="G^d = G^e (default 97.2; 'inf' for neo-Hookean)")


def balloon_from_args(args: argparse.Namespace) -> tuple[Geometry, Material]:
    model = "neo-hookean" if math.isinf(args.gent) else "gent"
    return Geometry(args.td, args.te), Material(mu_ratio=args.mu_ratio, Gd=args.gent, Ge=args.gent, model=model)


def _fundamental_arguments(p):
    balloon_arguments(p)
    p.add_argument("--V", type=float, help="voltage V̄")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--P", type=float, help="pressure P̄")
    g.add_argument("--lambda-i", type=float, help="inner hoop stretch lambda_i")


@command("fundamental", "the radially symmetric state", _fundamental_arguments)
def _fundamental(args):
    from reproduction import radial

    geometry, material = balloon_from_args(args)
    if args.lambda_i is not None:
        if args.V is None:
            raise InputError("fundamental: give --V with --lambda-i (or --P with --lambda-i to solve for V̄)")
        return radial.state_at_stretch(args.lambda_i, args.V, geometry, material).to_dict()
    if args.V is None:
        raise InputError("fundamental: --P needs --V (both loads), or use --lambda-i")
    roots = radial.equilibria(args.P, args.V, geometry, material)
    states = [radial.state_at_stretch(lam, args.V, geometry, material).to_dict() for lam in roots]
    return {"P": args.P, "V": args.V, "solutions": states}


def _snap_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--V", type=float, help="fixed voltage V̄ (pressure-controlled path)")
    g.add_argument("--P", type=float, help="fixed pressure P̄ (voltage-controlled path)")
    p.add_argument("--control", choices=("P", "V"), help="control parameter (default: the one not fixed)")


@command("snap", "limit points (snap-through) of the loading curve", _snap_arguments)
def _snap(args):
    from reproduction import radial

    geometry, material = balloon_from_args(args)
    control = args.control or ("P" if args.V is not None else "V")
    if control == "P":
        if args.V is None:
            raise InputError("snap: a pressure-controlled path (--control P) needs the fixed voltage --V")
        points = radial.pressure_limit_points(args.V, geometry, material)
    else:
        if args.P is None:
            raise InputError("snap: a voltage-controlled path (--control V) needs the fixed pressure --P")
        points = radial.voltage_limit_points(args.P, geometry, material)
    return {"control": control, "limit_points": [p.to_dict() for p in points]}


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m reproduction", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, (help, arguments, _) in COMMANDS.items():
        p = sub.add_parser(name, help=help)
        arguments(p)
        p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    return parser


def _print_plain(data: dict) -> None:
    for key, value in data.items():
        if isinstance(value, list):
            print(f"{key}:")
            for item in value:
                print("  - " + ", ".join(f"{k}={v:.10g}" if isinstance(v, float) else f"{k}={v}" for k, v in item.items())
                      if isinstance(item, dict) else f"  - {item}")
        else:
            print(f"{key}: {value:.10g}" if isinstance(value, float) else f"{key}: {value}")


def main(argv: list[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        data = COMMANDS[args.command][2](args)
    except (InputError, ConvergenceError) as err:
        print(f"error: {err}".replace("\n", " "), file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(data))
    else:
        _print_plain(data)
    return 0
