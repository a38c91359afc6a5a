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
import os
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


def _detect_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--V", type=float, help="fixed voltage V̄ (the pressure P̄ varies)")
    g.add_argument("--P", type=float, help="fixed pressure P̄ (the voltage V̄ varies)")
    p.add_argument("--side", choices=("compression", "extension"), default="compression",
                   help="direction along the branch: lambda_i decreasing (compression) or increasing")
    p.add_argument("--mesh", choices=("coarse", "default", "paper"), default="coarse", help="mesh density")
    p.add_argument("--K", type=float, default=1e3, help="bulk modulus ratio K/mu (default 1e3)")
    p.add_argument("--xdmf", help="write the critical state and mode to this .xdmf file")
    p.add_argument("--points", action="store_true", help="include the branch points in the answer")


@command("detect", "bifurcations and folds of the fundamental branch by finite elements and SLEPc", _detect_arguments)
def _detect(args):
    try:
        from reproduction.fem.detect import detect_bifurcations
    except ImportError as err:
        raise InputError(f"detect needs Debian's python3-dolfinx, petsc4py, slepc4py and gmsh: {err}") from None
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank != 0:  # under mpirun one answer, from rank 0
        sys.stdout = open(os.devnull, "w")
    geometry, material = balloon_from_args(args)
    out = detect_bifurcations(geometry, material, V=args.V, P=args.P, side=args.side, mesh=args.mesh,
                              kappa=args.K, xdmf=args.xdmf)
    if not args.points:
        out.pop("points")
    return out


def _modes(text: str) -> tuple[int, ...]:
    """`1-11` (a range), `2,5` (a list) or `5` (one mode)."""
    try:
        if "-" in text:
            lo, hi = (int(x) for x in text.split("-"))
            modes = tuple(range(lo, hi + 1))
        else:
            modes = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a range 1-11, a list 2,5 or one mode 5") from None
    if not modes or min(modes) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: modes are integers >= 1")
    return modes


def _path_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--V", type=float, help="fixed voltage V̄: load by pressure")
    g.add_argument("--P", type=float, help="fixed pressure P̄: load by voltage")
    p.add_argument("--modes", type=_modes, default=tuple(range(1, 61)), help="1-11, 2,5 or 5 (default 1-60)")
    p.add_argument("--side", choices=("compression", "extension"),
                   help="direction of the pressure-controlled path (default compression; --P implies extension)")
    p.add_argument("--electrical", choices=("grounded-interface", "passive-coating"), default="grounded-interface",
                   help="electrical condition at r_m (docs/incremental.md)")


def _loading_path(args, geometry, material):
    from reproduction import stability

    if args.V is not None:
        return stability.loading_path(geometry, material, "P", args.V, args.side or "compression")
    return stability.loading_path(geometry, material, "V", args.P, args.side or "extension")


def _nan_to_none(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in d.items()}


@command("critical", "critical inner stretch of each mode along a loading path (impedance method)", _path_arguments)
def _critical(args):
    from reproduction import stability

    from reproduction.progress import Progress

    geometry, material = balloon_from_args(args)
    path = _loading_path(args, geometry, material)
    with Progress(len(args.modes), "critical") as bar:
        points = stability.critical_points(path, args.modes, args.electrical, progress=bar.step)
    first = stability.marginal(points, path)
    surface = stability.surface_threshold(path)
    return {"control": path.control, "fixed": path.fixed, "side": path.side, "start": path.start, "end": path.end,
            "electrical": args.electrical, "modes": [_nan_to_none(p.to_dict()) for p in points],
            "critical": first.to_dict() if first else None,
            # m -> ∞ (inner-face half-space); when the critical mode is the largest searched, modes beyond it
            # come earlier, down to this limit
            "critical_is_largest_mode": bool(first and first.m == max(args.modes)),
            "surface_limit": _nan_to_none(surface.to_dict()) if surface.found else None}


def _marginal_arguments(p):
    _path_arguments(p)
    p.add_argument("--sweep", choices=("te", "td"), required=True, help="the radius ratio swept from its given value")
    p.add_argument("--to", type=float, required=True, help="last value of the swept radius ratio")
    p.add_argument("--count", type=int, default=60, help="number of values (default 60)")


@command("marginal", "marginal stability threshold swept over t^e or t^d", _marginal_arguments)
def _marginal(args):
    import numpy as np

    from reproduction import stability
    from reproduction.progress import Progress

    geometry, material = balloon_from_args(args)
    if args.count < 2:
        raise InputError(f"--count {args.count}: a sweep needs at least 2 values")
    start = getattr(geometry, args.sweep)
    values = np.linspace(start, args.to, args.count)
    geometries = [Geometry(v, geometry.te) if args.sweep == "td" else Geometry(geometry.td, v) for v in values]
    paths = [_loading_path(args, g, material) for g in geometries]
    with Progress(len(args.modes), f"marginal {args.sweep}") as bar:
        columns = []
        for m in args.modes:
            columns.append(stability.first_roots(paths, m, args.electrical))
            bar.step(f"m={m}")
    table = np.column_stack(columns)
    rows = []
    for v, path, row in zip(values, paths, table):
        found = [(abs(lam - path.start), m, lam) for m, lam in zip(args.modes, row) if not math.isnan(lam)]
        if found:
            _, m, lam = min(found)
            P, V = path.loads(np.array([lam]))
            rows.append({args.sweep: float(v), "m": m, "lambda_i": float(lam), "P": float(P[0]), "V": float(V[0])})
        else:
            rows.append({args.sweep: float(v), "m": None, "lambda_i": None, "P": None, "V": None})
    return {"sweep": args.sweep, "control": paths[0].control, "fixed": paths[0].fixed, "side": paths[0].side,
            "electrical": args.electrical, "modes": [min(args.modes), max(args.modes)], "thresholds": rows}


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
