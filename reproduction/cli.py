"""Command line: `python -m reproduction <command> ... [--json]`.

Each command is registered with `@command(name, help, arguments)`: `arguments(parser)` declares its flags
and the decorated `run(args) -> dict` computes the answer as plain data.  Under `--json` that dict is printed
as one JSON object; otherwise as `key: value` lines.  Bad input exits with code 2 and one line on stderr.
Flags use the paper's dimensionless quantities (P̄, V̄, t^d, t^e, mu^e/mu^d).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import sys
from pathlib import Path
from typing import Callable

from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import MESHES, FemSettings, Geometry, Loading, Material, Scene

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


def _needs_fem(command: str, err: ImportError) -> InputError:
    return InputError(f"{command} needs Debian's python3-dolfinx, petsc4py, slepc4py and gmsh: {err}")


def _answer_from_rank_0() -> None:
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank != 0:  # under mpirun one answer, from rank 0
        sys.stdout = open(os.devnull, "w")


def _detect_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--V", type=float, help="fixed voltage V̄ (the pressure P̄ varies)")
    g.add_argument("--P", type=float, help="fixed pressure P̄ (the voltage V̄ varies)")
    p.add_argument("--side", choices=("compression", "extension"), default="compression",
                   help="direction along the branch: lambda_i decreasing (compression) or increasing")
    p.add_argument("--mesh", choices=MESHES, default="coarse", help="mesh density")
    p.add_argument("--K", type=float, default=1e3, help="bulk modulus ratio K/mu (default 1e3)")
    p.add_argument("--xdmf", help="write the critical state and mode to this .xdmf file")
    p.add_argument("--points", action="store_true", help="include the branch points in the answer")


@command("detect", "bifurcations and folds of the fundamental branch by finite elements and SLEPc", _detect_arguments)
def _detect(args):
    try:
        from reproduction.fem.detect import detect_bifurcations
    except ImportError as err:
        raise _needs_fem("detect", err) from None
    _answer_from_rank_0()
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
        table, critical = stability.marginal_sweep(paths, args.modes, args.electrical,
                                                   progress=lambda m: bar.step(f"m={m}"))
    rows = []
    for v, path, row, k in zip(values, paths, table, critical):
        if k >= 0:
            m, lam = args.modes[k], row[k]
            P, V = path.loads(np.array([lam]))
            rows.append({args.sweep: float(v), "m": m, "lambda_i": float(lam), "P": float(P[0]), "V": float(V[0])})
        else:
            rows.append({args.sweep: float(v), "m": None, "lambda_i": None, "P": None, "V": None})
    return {"sweep": args.sweep, "control": paths[0].control, "fixed": paths[0].fixed, "side": paths[0].side,
            "electrical": args.electrical, "modes": [min(args.modes), max(args.modes)], "thresholds": rows}


def _postbuckling_arguments(p):
    # no defaults here: what is not given comes from reproduction.fem.postbuckling.Case (the paper's scene)
    p.add_argument("--te", type=float, required=True, help="t^e = R_m/R_o (the paper: 0.9, 0.95, 1)")
    p.add_argument("--side", default="compression", help="compression (P̄ < 0, default) or extension (P̄ > 0)")
    p.add_argument("--out", required=True, help="folder of the branches (CSV + states; a rerun resumes them)")
    p.add_argument("--td", type=float, help="t^d = R_i/R_m (default 0.9, the paper's)")
    p.add_argument("--mu-ratio", type=float, help="mu^e/mu^d (default 10, the paper's)")
    p.add_argument("--V", type=float, help="voltage V̄ (default 0.3, the paper's)")
    p.add_argument("--mesh", help=f"mesh density: {', '.join(MESHES)} (default coarse)")
    p.add_argument("--kappa", type=float, help="bulk modulus ratio K/mu (default 1e3)")
    p.add_argument("--A-max", type=float, help="stop when the amplitude A exceeds this (default 0.3)")
    p.add_argument("--P-min", type=float, help="lower end of the P̄ range (default -1.2)")
    p.add_argument("--P-max", type=float, help="upper end of the P̄ range (default 0.2)")
    p.add_argument("--delta-A", type=float,
                   help="imperfection: the mesh moved by delta A R_o times the critical mode (default 1e-5)")
    p.add_argument("--both-signs", action="store_true", help="follow +delta A and -delta A")
    p.add_argument("--switch", action="store_true",
                   help="beyond the paper: perfect mesh, switch along +-the null vector (odd modes only)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def _postbuckling_case(args, pb):
    """The Case of the flags, validated: the side by Case, the balloon, voltage and mesh by the scene classes,
    the P̄ range by the continuation settings; the amplitudes here."""
    from dataclasses import replace

    given = {"td": args.td, "mu_ratio": args.mu_ratio, "V": args.V, "mesh": args.mesh, "kappa": args.kappa,
             "A_max": args.A_max}
    case = pb.Case(te=args.te, side=args.side, **{k: v for k, v in given.items() if v is not None})
    lo, hi = case.P_range
    case = replace(case, P_range=(lo if args.P_min is None else args.P_min, hi if args.P_max is None else args.P_max))
    Scene(case.geometry, case.material, Loading(control="P", V=case.V), asks=("fem",),
          fem=FemSettings(mesh=case.mesh, K=case.kappa))
    try:
        pb.default_settings(case)
    except InputError as err:
        raise InputError(f"--P-min/--P-max: {err}") from None
    lo, hi = case.P_range
    if not (lo < 0.0 <= hi if case.side == "compression" else lo <= 0.0 < hi):
        raise InputError(f"P̄ range [{lo}, {hi}]: the {case.side} path starts at P̄ = 0 and needs room to "
                         f"{'decrease' if case.side == 'compression' else 'increase'} from there")
    if not case.A_max > 0.0:
        raise InputError(f"--A-max {case.A_max}: the amplitude at which to stop must be positive")
    if args.switch and (args.delta_A is not None or args.both_signs):
        raise InputError("--switch follows the perfect mesh: --delta-A and --both-signs do not apply to it")
    if args.delta_A is not None and not 0.0 < abs(args.delta_A) < 0.01:
        raise InputError(f"--delta-A {args.delta_A}: an imperfection needs 0 < |delta A| < 0.01 (R_o = 1)")
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise InputError(f"--out {args.out}: exists and is not a folder")
    return case


def _branch_summary(label: str, result, departure_P: float | None, P_c: float, **extra) -> dict:
    import numpy as np

    return {"branch": label, **extra, "status": result.status, "points": len(result.branch), "departure_P": departure_P,
            "departure_offset": None if departure_P is None else departure_P / P_c - 1.0,
            "max_abs_A": float(np.nanmax(result.branch.column("A"))),
            "csv": None if result.branch.path is None else str(result.branch.csv_path),
            "end": result.branch.parameters.get("end")}  # the tangent where a branch could not go further


@command("postbuckling", "post-buckling branches by finite elements and continuation (Section 5)",
         _postbuckling_arguments)
def _postbuckling(args):
    try:
        from reproduction.fem import postbuckling as pb

        case = _postbuckling_case(args, pb)
        importlib.import_module("reproduction.fem.model")  # dolfinx, PETSc: fail here, with the reason
    except ImportError as err:
        raise _needs_fem("postbuckling", err) from None
    _answer_from_rank_0()

    critical = pb.critical_mode(case)
    stem = Path(args.out) / (f"te{case.te:g}-td{case.td:g}-mu{case.mu_ratio:g}-V{case.V:g}-{case.side}-"
                             f"{case.mesh}-K{case.kappa:g}")
    summary = {**case.to_dict(), "method": "switch" if args.switch else "imperfect", "m": critical["m"],
               "P_c": critical["P"], "lambda_i_c": critical["lambda_i"]}
    if args.switch:
        if critical["m"] % 2 == 0:
            raise InputError(f"--switch: the critical mode m = {critical['m']} is even and the perfect mesh leaves "
                             "the symmetric state before its eigenvalue crosses zero (docs/postbuckling.md); "
                             "use the imperfect mesh (no --switch)")
        fundamental, problem = pb.fundamental_run(case, path=f"{stem}-fundamental", quiet=args.quiet)
        try:
            out = pb.switch_run(case, fundamental, problem, paths=(f"{stem}-phi+", f"{stem}-phi-"), quiet=args.quiet)
        except InputError as err:
            raise InputError(f"--switch: {err} (it stopped: {fundamental.status}, at P̄ = "
                             f"{fundamental.branch[-1].p:.6g})") from None
        summary.update(crossing_m=out["m"], crossing_P=out["P_c"], fundamental_csv=str(fundamental.branch.csv_path))
        # a switched branch leaves the fundamental one at the located crossing
        branches = [_branch_summary(f"phi{sign:+d}", res, out["P_c"], critical["P"], sign=sign)
                    for sign, res in out["branches"].items()]
    else:
        vector = pb.critical_eigenvector(case, critical, Path(f"{stem}-mode.npy"), quiet=args.quiet)
        delta = pb.DELTA_A if args.delta_A is None else args.delta_A
        branches = []
        for d in (delta, -delta) if args.both_signs else (delta,):
            result, problem = pb.imperfect_run(case, d, path=f"{stem}-dA{d:+g}", critical=critical, mode=vector,
                                               quiet=args.quiet)
            try:
                departure, note = pb.departure(result), {}
            except ConvergenceError as err:  # the path never bends onto a bifurcated branch
                departure, note = None, {"note": str(err)}
            branches.append(_branch_summary(f"dA{d:+g}", result, departure, critical["P"], delta_A=d, **note))
    summary.update(dofs=problem.model.n_dofs, branches=branches)
    return summary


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
