"""Command line: `python -m reproduction <command> ... [--json]`.

Every command is a thin front-end: it builds a Scene from its flags (what a flag does not set keeps the scene's
default, `reproduction.scene`) and asks the pipeline (`reproduction.pipeline`) for one answer.  `run SCENE.toml`
asks for everything the scene file lists.  Each command is registered with `@command(name, help, arguments)`:
`arguments(parser)` declares its flags and the decorated `run(args) -> dict` returns the answer as plain data.
Under `--json` that dict is printed as one JSON object (NaN and infinity are refused: a number that is not found
is null, with a reason beside it); otherwise as `key: value` lines.  Bad input exits with code 2 and one line on
stderr; Ctrl-C exits with code 130 and one line saying what was kept.  Flags use the paper's dimensionless
quantities (P̄, V̄, t^d, t^e, mu^e/mu^d).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Callable

from reproduction import paper
from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import (CONTROLS, ELECTRICAL_READINGS, MESHES, FemSettings, Geometry, Loading, Material,
                                PostbucklingSettings, Scene, StabilitySettings, WhichBranchSettings, default,
                                parse_modes)

COMMANDS: dict[str, tuple[str, Callable, Callable]] = {}


def command(name: str, help: str, arguments: Callable[[argparse.ArgumentParser], None]):
    def register(run: Callable[[argparse.Namespace], dict]):
        COMMANDS[name] = (help, arguments, run)
        return run
    return register


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2, as for every bad input
        raise InputError(f"{self.prog}: {message}")


def finite(text: str) -> float:
    """A float flag: a finite number (NaN and infinity mean nothing for a load, a ratio or a step)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"{text!r}: a finite number is needed")
    return x


def _gent(text: str) -> float:
    """G^d = G^e: a positive number, or `inf` / `neo-hookean` for the neo-Hookean limit."""
    if text.lower() == "neo-hookean":
        return math.inf
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if math.isnan(x):
        raise argparse.ArgumentTypeError(f"{text!r}: a finite number is needed")
    if not x > 0:
        raise argparse.ArgumentTypeError(f"{text!r}: the Gent parameter must be positive (or inf for neo-Hookean)")
    return x


def _modes(text: str) -> tuple[int, ...]:
    try:
        return parse_modes(text)
    except InputError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def balloon_arguments(p: argparse.ArgumentParser, required: bool = True) -> None:
    """Geometry and material flags shared by the commands."""
    p.add_argument("--td", type=finite, required=required, help="t^d = R_i/R_m of the DE layer (1: elastic monolayer)")
    p.add_argument("--te", type=finite, required=required, help="t^e = R_m/R_o of the elastic layer (1: DE monolayer)")
    p.add_argument("--mu-ratio", type=finite, default=None if not required else default(Material, "mu_ratio"),
                   help=f"mu^e/mu^d (default {default(Material, 'mu_ratio'):g})")
    p.add_argument("--gent", type=_gent, default=None if not required else default(Material, "Gd"),
                   help=f"G^d = G^e (default {default(Material, 'Gd'):g}; 'inf' for neo-Hookean)")


def material_from(args, base: Material = Material()) -> Material:
    """The material of the flags; what they leave unset comes from `base`."""
    mu = base.mu_ratio if args.mu_ratio is None else args.mu_ratio
    if args.gent is None:
        return dataclasses.replace(base, mu_ratio=mu)
    return Material(mu_ratio=mu, Gd=args.gent, Ge=args.gent, model="neo-hookean" if math.isinf(args.gent) else "gent")


def scene_from(args, asks, loading: Loading, **parts) -> Scene:
    return Scene(Geometry(args.td, args.te), material_from(args), loading, asks=asks, **parts)


def _answer(scene: Scene, ask: str, **options) -> dict:
    from reproduction import pipeline
    return pipeline.run(scene.replace(asks=(ask,)), quiet=True, **options)[ask]


# --- the radially symmetric solution ---------------------------------------------------------------------
def _control_arguments(p, stepped: bool = True) -> None:
    """The loads beyond the paper's (docs/incremental.md §10) and the breakdown field."""
    p.add_argument("--Q", type=finite, help="charge Q̄ = Q/(4π R_o² √(ε μ^d)) instead of the voltage")
    if stepped:
        p.add_argument("--control", choices=CONTROLS,
                       help="the stepped load: P, V, Q, gas (amount of gas) or volume (default: P with --V or --Q, "
                            "else V)")
    p.add_argument("--gas-amount", type=finite,
                   help="n̄ = P̄ (v̄_cav + v̄_res) of a fixed amount of ideal gas (volumes in 4π R_o³/3)")
    p.add_argument("--reservoir", type=finite, help="reservoir volume v̄_res of the gas (default 0)")
    p.add_argument("--breakdown", type=finite, metavar="EB", help="breakdown field Ē_B0 (answers carry `failure`)")
    p.add_argument("--breakdown-exponent", type=finite, metavar="k", help="Ē_B = Ē_B0 λ_i^k (default 0)")


def _extra_loads(args) -> dict:
    """The Loading fields of `_control_arguments` (defaults for a command without them, such as detect)."""
    get = lambda name: getattr(args, name, None)
    return {"Q": get("Q"), "gas_amount": get("gas_amount"), "reservoir": get("reservoir") or 0.0,
            "breakdown": get("breakdown"), "breakdown_exponent": get("breakdown_exponent") or 0.0}


def _fundamental_arguments(p):
    balloon_arguments(p)
    p.add_argument("--V", type=finite, help="voltage V̄")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--P", type=finite, help="pressure P̄")
    g.add_argument("--lambda-i", type=finite, help="inner hoop stretch lambda_i")
    _control_arguments(p, stepped=False)


@command("fundamental", "the radially symmetric state", _fundamental_arguments)
def _fundamental(args):
    if args.V is None and args.Q is None:
        raise InputError("fundamental: give --V (or --Q) with --P or --gas-amount (the loads) or with --lambda-i "
                         "(the pressure follows)")
    if (args.P is not None) + (args.gas_amount is not None) + (args.lambda_i is not None) != 1:
        raise InputError("fundamental: give one of --P, --gas-amount (the loads) or --lambda-i (the pressure follows)")
    loading = Loading(control="gas" if args.gas_amount is not None else "P", V=args.V or 0.0,
                      P=args.P if args.P is not None else 0.0, lambda_i=args.lambda_i, **_extra_loads(args))
    answer = _answer(scene_from(args, ("fundamental",), loading), "fundamental")
    answer.pop("curve")
    return answer


def _snap_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--V", type=finite, help="fixed voltage V̄ (pressure-controlled path)")
    g.add_argument("--P", type=finite, help="fixed pressure P̄ (voltage-controlled path)")
    _control_arguments(p)


def _control(args) -> Loading:
    """The loading path of the flags: --V (or --Q) fixes the electrodes and loads by P̄, --P (or --gas-amount)
    fixes the cavity and loads by V̄; --control Q, gas or volume steps the charge, the gas amount or the volume."""
    extra = _extra_loads(args)
    electrodes = args.V is not None or extra["Q"] is not None
    control = getattr(args, "control", None) or ("P" if electrodes else "V")
    if control in ("P", "gas", "volume") and not electrodes:
        raise InputError(f"a {control}-controlled path (--control {control}) needs the fixed voltage --V or charge --Q")
    if control in ("V", "Q") and args.P is None and extra["gas_amount"] is None:
        raise InputError(f"a {control}-controlled path (--control {control}) needs the fixed pressure --P or "
                         "--gas-amount")
    return Loading(control=control, V=args.V or 0.0, P=args.P or 0.0, **extra)


@command("snap", "limit points (snap-through) of the loading curve", _snap_arguments)
def _snap(args):
    return _answer(scene_from(args, ("limit_points",), _control(args)), "limit_points")


# --- linear stability ----------------------------------------------------------------------------------------
def _path_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--V", type=finite, help="fixed voltage V̄: load by pressure")
    g.add_argument("--P", type=finite, help="fixed pressure P̄: load by voltage")
    _control_arguments(p)
    p.add_argument("--modes", type=_modes, default=default(StabilitySettings, "modes"),
                   help="1-11, 2,5 or 5 (default 1-60, beyond the paper's 11)")
    p.add_argument("--side", choices=("compression", "extension"),
                   help="direction of the pressure-controlled path (default compression; --P implies extension)")
    p.add_argument("--electrical", choices=ELECTRICAL_READINGS, default=default(StabilitySettings, "electrical"),
                   help="electrical condition at r_m (docs/incremental.md)")


def _path_scene(args, asks=("stability",), geometry: Geometry | None = None) -> Scene:
    loading = _control(args)
    side = args.side or loading.sides[0]
    if side not in loading.sides:
        raise InputError(f"a {loading.control}-controlled path only inflates: --side must be extension")
    return Scene(geometry or Geometry(args.td, args.te), material_from(args),
                 dataclasses.replace(loading, side=side), asks=asks,
                 stability=StabilitySettings(modes=args.modes, electrical=args.electrical))


@command("critical", "critical inner stretch of each mode along a loading path (impedance method)", _path_arguments)
def _critical(args):
    scene = _path_scene(args)
    (answer,) = _answer(scene, "stability").values()
    return answer


def _marginal_arguments(p):
    _path_arguments(p)
    p.add_argument("--sweep", choices=("te", "td"), required=True, help="the radius ratio swept from its given value")
    p.add_argument("--to", type=finite, required=True, help="last value of the swept radius ratio")
    p.add_argument("--count", type=int, default=60, help="number of values (default 60)")


@command("marginal", "marginal stability threshold swept over t^e or t^d", _marginal_arguments)
def _marginal(args):
    import numpy as np

    from reproduction import pipeline
    from reproduction.store import Store

    if not 2 <= args.count <= 10000:
        raise InputError(f"--count {args.count}: a sweep needs between 2 and 10000 values")
    start = getattr(args, args.sweep)
    values = np.linspace(start, args.to, args.count)
    geometries = [Geometry(float(v), args.te) if args.sweep == "td" else Geometry(args.td, float(v)) for v in values]
    scenes = [_path_scene(args, geometry=g) for g in geometries]
    pairs = [(s, s.loading.sides[0]) for s in scenes]
    answers = pipeline.stability_answers(pairs, Store(None), workers=min(2, os.cpu_count() or 1),
                                         label=f"marginal {args.sweep}")
    rows = []
    for v, a in zip(values, answers):
        c = a["critical"]
        rows.append({args.sweep: float(v), **({"m": None, "lambda_i": None, "P": None, "V": None} if c is None else c)})
    first = answers[0]
    return {"sweep": args.sweep, "control": first["control"], "fixed": first["fixed"], "side": first["side"],
            "electrical": args.electrical, "modes": [min(args.modes), max(args.modes)], "thresholds": rows}


# --- traced boundaries and design ----------------------------------------------------------------------
def _span(text: str) -> tuple[float, float]:
    try:
        a, b = (finite(x) for x in text.split(":"))
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"{text!r}: expected A:B, two finite numbers") from None
    return a, b


def _over(text: str) -> tuple[str, float, float]:
    """--over NAME=A:B: the scene parameter traced and its range."""
    from reproduction.boundaries.trace import PARAMETERS

    name, _, span = text.partition("=")
    names = {flag: key for key, flag in PARAMETERS.items()}
    if name not in names:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=A:B with NAME one of {', '.join(names)}")
    return (names[name], *_span(span))


def _traced_scene(args) -> Scene:
    """The scene of the flags; without --modes the paper's 1-11 are traced and 12-60 searched beyond them."""
    given = args.modes is not None
    args.modes = args.modes if given else paper.PAPER_MODES
    scene = _path_scene(args)
    return scene if given else scene.replace(stability={"beyond": paper.MORE_MODES})


def _trace_arguments(p):
    _path_arguments(p)
    p.set_defaults(modes=None)
    p.add_argument("--over", type=_over, required=True, metavar="NAME=A:B",
                   help="the parameter traced (te, td, mu-ratio, or the fixed load: V under pressure control, P under "
                        "voltage control) from A to B")


@command("trace", "marginal curves, mode switches and limit points traced over a scene parameter", _trace_arguments)
def _trace(args):
    from reproduction.boundaries import trace
    from reproduction.progress import Progress
    from reproduction.store import plain

    name, a, b = args.over
    scene = _traced_scene(args)
    side = scene.loading.sides[0]
    trace.Family(scene, side, name).check(a, b)
    with Progress(trace.CHECKS - 1, f"trace {trace.PARAMETERS[name]}") as bar:
        out = trace.marginal(scene, side, name, a, b, progress=bar.step)
    folds = trace.limit_curves(scene, side, name, a, b)
    answer = {"parameter": name, "side": side, "electrical": out["electrical"], "modes": out["modes"],
              "envelope": out["envelope"], "switches": out["switches"], "jumps": out["jumps"],
              "turns": out["turns"], "beyond_first": out["beyond_first"],
              "folds": [{**p, "kind": c["kind"]} for c in folds["curves"] for p in c["points"]],
              "fold_turns": folds["turns"], "critical_is_largest_mode": out["critical_is_largest_mode"]}
    if args.json:
        answer["curves"] = out["curves"]
    return plain(answer)


def _design_arguments(p):
    from reproduction.boundaries.design import KINDS

    _path_arguments(p)
    p.set_defaults(modes=None)
    p.add_argument("--suppress", choices=KINDS, required=True, help="the instability to suppress")
    p.add_argument("--vary", choices=("te", "td", "mu-ratio"), required=True, help="the parameter designed")
    p.add_argument("--up-to", type=finite, help="the operating value of the stepped load (P̄ under pressure control, "
                                                "V̄ under voltage control); without it, along the whole path")
    p.add_argument("--range", type=_span, metavar="A:B", help="the values of the varied parameter searched "
                                                             "(default: its whole range)")


@command("design", "the boundary value of a parameter that suppresses an instability, with sensitivities",
         _design_arguments)
def _design(args):
    from reproduction.boundaries import design
    from reproduction.store import plain

    if args.side is not None:
        raise InputError("design: the side follows from --suppress (necking and wrinkling: extension, buckling: "
                         "compression)")
    args.side = "extension" if args.suppress != "buckling" or args.P is not None else "compression"
    scene = _traced_scene(args)
    if args.up_to is not None:
        stepped = "P" if scene.loading.control == "P" else "V"
        scene = scene.replace(loading={stepped: args.up_to})
    return plain(design.design(scene, args.suppress, args.vary.replace("-", "_"), bounds=args.range))


# --- finite elements ---------------------------------------------------------------------------------------------
def _needs_fem(command: str, err: ImportError) -> InputError:
    return InputError(f"{command} needs Debian's python3-dolfinx, petsc4py, slepc4py and gmsh: {err}")


def _answer_from_rank_0() -> None:
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank != 0:  # under mpirun one answer, from rank 0
        sys.stdout = open(os.devnull, "w")


def _output_path(flag: str, value: str | None, suffix: str | None = None) -> Path | None:
    """A file or folder named on the command line: never empty, in a folder that exists."""
    if value is None:
        return None
    if not value.strip():
        raise InputError(f"{flag}: an empty path (it would write into the current folder unasked)")
    path = Path(value)
    if suffix and path.suffix != suffix:
        raise InputError(f"{flag} {value}: expected a {suffix} file")
    if not path.resolve().parent.is_dir():
        raise InputError(f"{flag} {value}: the folder {path.resolve().parent} does not exist")
    return path


def _detect_arguments(p):
    balloon_arguments(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--V", type=finite, help="fixed voltage V̄ (the pressure P̄ varies)")
    g.add_argument("--P", type=finite, help="fixed pressure P̄ (the voltage V̄ varies)")
    _control_arguments(p)
    p.add_argument("--side", choices=("compression", "extension"), default="compression",
                   help="direction along the branch: lambda_i decreasing (compression) or increasing")
    p.add_argument("--model", choices=("axisymmetric", "3d"), default=default(FemSettings, "model"),
                   help="the paper's axisymmetric section or the whole shell in 3D")
    p.add_argument("--mesh", choices=MESHES, default=default(FemSettings, "mesh"), help="mesh density")
    p.add_argument("--K", type=finite, default=default(FemSettings, "K"), help="bulk modulus ratio K/mu")
    p.add_argument("--xdmf", help="write the critical state and mode to this .xdmf file")
    p.add_argument("--points", action="store_true", help="include the branch points in the answer")


@command("detect", "bifurcations and folds of the fundamental branch by finite elements and SLEPc", _detect_arguments)
def _detect(args):
    loading = dataclasses.replace(_control(args), side=args.side)
    scene = scene_from(args, ("fem",), loading, fem=FemSettings(model=args.model, mesh=args.mesh, K=args.K))
    xdmf = _output_path("--xdmf", args.xdmf, ".xdmf")
    try:
        importlib.import_module("reproduction.fem.axisymmetric.model")  # dolfinx, PETSc: fail here, with the reason
    except ImportError as err:
        raise _needs_fem("detect", err) from None
    _answer_from_rank_0()
    from reproduction import pipeline

    (answer,) = pipeline.fem(scene, xdmf=None if xdmf is None else str(xdmf)).values()
    if not args.points:
        answer.pop("points", None)
    return answer


def _which_branch_arguments(p):
    balloon_arguments(p)
    p.add_argument("--V", type=finite, default=0.0, help="fixed voltage V̄ (the pressure P̄ varies; default 0)")
    p.add_argument("--side", choices=("compression", "extension"), default="compression",
                   help="direction along the branch: lambda_i decreasing (compression) or increasing")
    p.add_argument("--mesh", choices=MESHES, default=default(FemSettings, "mesh"),
                   help=f"3D mesh level (default {default(FemSettings, 'mesh')})")
    p.add_argument("--K", type=finite, default=default(FemSettings, "K"), help="bulk modulus ratio K/mu")
    seeds = ",".join(str(k) for k in default(WhichBranchSettings, "seeds"))
    p.add_argument("--seeds", type=_seeds,
                   help=f"random imperfections, one per seed (comma-separated integers; default {seeds}; 'none')")
    p.add_argument("--types", type=lambda text: tuple(text.split(",")),
                   help="the isotropy types to follow (default all of the critical degree, e.g. O(2)^-,D3^d)")
    p.add_argument("--imperfection", type=finite, default=None,
                   help="RMS radial displacement delta of the mesh nodes by each imperfection (R_o = 1; default "
                        f"{default(WhichBranchSettings, 'imperfection'):g})")
    p.add_argument("--A-end", type=finite, default=None,
                   help=f"stop each path when A passes this (default {default(WhichBranchSettings, 'A_end'):g})")
    p.add_argument("--no-axisymmetric", action="store_true",
                   help="skip the axisymmetric model's path with the same imperfection")
    p.add_argument("--rows", action="store_true", help="include every path's points in the answer")


def _seeds(text: str) -> tuple[int, ...]:
    if text.strip().lower() == "none":
        return ()
    try:
        return tuple(int(k) for k in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated integers or 'none'") from None


@command("which-branch", "3D: the paths of balloons imperfect along each isotropy type of the first (2m+1)-fold "
         "threshold and at random (docs/fem3d.md)", _which_branch_arguments)
def _which_branch(args):
    loading = Loading(control="P", V=args.V, side=args.side)
    chosen = {k: v for k, v in (("seeds", args.seeds), ("types", args.types), ("imperfection", args.imperfection),
                                ("A_end", args.A_end)) if v is not None}
    scene = scene_from(args, ("which_branch",), loading, fem=FemSettings(model="3d", mesh=args.mesh, K=args.K),
                       which_branch=WhichBranchSettings(axisymmetric=not args.no_axisymmetric, **chosen))
    try:
        importlib.import_module("reproduction.fem.shell.model")
    except ImportError as err:
        raise _needs_fem("which-branch", err) from None
    _answer_from_rank_0()
    from reproduction import pipeline

    (answer,) = pipeline.which_branch(scene).values()
    if not args.rows:
        for path in list(answer["typed"].values()) + answer["random"]:
            path.pop("rows")
    return answer


def _postbuckling_arguments(p):
    # what a flag does not set comes from the paper's scene (reproduction.paper.postbuckling_scene)
    p.add_argument("--te", type=finite, required=True, help="t^e = R_m/R_o (the paper: 0.9, 0.95, 1)")
    p.add_argument("--side", choices=("compression", "extension"), default="compression",
                   help="compression (P̄ < 0, default) or extension (P̄ > 0)")
    p.add_argument("--out", required=True, help="the results store of the branches (CSV + states; a rerun resumes)")
    p.add_argument("--td", type=finite, help=f"t^d = R_i/R_m (default {paper.BILAYER_TD:g}, the paper's)")
    p.add_argument("--mu-ratio", type=finite, help=f"mu^e/mu^d (default {paper.BILAYER_MU:g}, the paper's)")
    p.add_argument("--gent", type=_gent, help=f"G^d = G^e (default {default(Material, 'Gd'):g})")
    p.add_argument("--V", type=finite, help=f"voltage V̄ (default {paper.BILAYER_V:g}, the paper's)")
    p.add_argument("--mesh", choices=MESHES, help=f"mesh density (default {default(FemSettings, 'mesh')})")
    p.add_argument("--kappa", type=finite, help=f"bulk modulus ratio K/mu (default {default(FemSettings, 'K'):g})")
    p.add_argument("--A-max", type=finite, help=f"stop when |A| exceeds this (default "
                                                f"{default(PostbucklingSettings, 'A_max'):g})")
    p.add_argument("--P-min", type=finite, help=f"lower end of the P̄ range "
                                                f"(default {default(PostbucklingSettings, 'P_min'):g})")
    p.add_argument("--P-max", type=finite, help=f"upper end of the P̄ range "
                                                f"(default {default(PostbucklingSettings, 'P_max'):g})")
    p.add_argument("--delta-A", type=finite, help="imperfection: the mesh moved by delta A R_o times the critical mode "
                                                  f"(default {default(PostbucklingSettings, 'delta_A'):g}; negative: "
                                                  "the other sign)")
    p.add_argument("--both-signs", action="store_true", help="follow +delta A and -delta A")
    p.add_argument("--switch", action="store_true",
                   help="beyond the paper: perfect mesh, switch along +-the null vector (odd modes only)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def _postbuckling_scene(args) -> Scene:
    base = paper.postbuckling_scene(args.te, args.side)
    if args.switch and (args.delta_A is not None or args.both_signs):
        raise InputError("--switch follows the perfect mesh: --delta-A and --both-signs do not apply to it")
    delta = default(PostbucklingSettings, "delta_A") if args.delta_A is None else args.delta_A
    if not 0 < abs(delta) < 0.01:
        raise InputError(f"--delta-A {delta:g}: an imperfection needs 0 < |delta A| < 0.01 (R_o = 1)")
    signs = "both" if args.both_signs else ("+" if delta > 0 else "-")
    changes = {"method": "switch" if args.switch else "imperfect", "delta_A": abs(delta), "signs": signs}
    for flag, field in (("A_max", "A_max"), ("P_min", "P_min"), ("P_max", "P_max")):
        if getattr(args, flag) is not None:
            changes[field] = getattr(args, flag)
    fem = {k: v for k, v in (("mesh", args.mesh), ("K", args.kappa)) if v is not None}
    geometry = Geometry(base.geometry.td if args.td is None else args.td, args.te)
    material = material_from(args, base.material)
    loading = Loading(control="P", V=base.loading.V if args.V is None else args.V, side=args.side)
    try:
        return base.replace(geometry=geometry, material=material, loading=loading, postbuckling=changes, fem=fem)
    except InputError as err:  # name the flag, not the scene field
        flag = next((f for field, f in POSTBUCKLING_FLAGS.items() if str(err).startswith(field)), None)
        raise InputError(f"{flag}: {err}" if flag else str(err)) from None


#: The scene fields the `postbuckling` flags set, for the messages.
POSTBUCKLING_FLAGS = {"A_max": "--A-max", "P̄ range": "--P-min/--P-max", "K =": "--kappa"}


@command("postbuckling", "post-buckling branches by finite elements and continuation (Section 5)",
         _postbuckling_arguments)
def _postbuckling(args):
    scene = _postbuckling_scene(args)
    out = _output_path("--out", args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {args.out}: exists and is not a folder")
    from reproduction import pipeline
    from reproduction.store import Store

    store = Store(out)
    critical = pipeline.critical_of(scene, args.side, store)  # the impedance threshold first: cheap refusals
    if scene.postbuckling.method == "switch" and critical["m"] % 2 == 0:
        raise InputError(f"--switch: the critical mode m = {critical['m']} is even and the perfect mesh leaves the "
                         "symmetric state before its eigenvalue crosses zero (docs/postbuckling.md); use the imperfect "
                         "mesh (no --switch)")
    try:
        importlib.import_module("reproduction.fem.axisymmetric.model")
    except ImportError as err:
        raise _needs_fem("postbuckling", err) from None
    _answer_from_rank_0()
    return pipeline.postbuckling(scene, store, quiet=args.quiet)[args.side]


# --- a whole scene -------------------------------------------------------------------------------------------------
def _run_arguments(p):
    p.add_argument("scene", help="a scene file (.toml or .json; docs/scenes.md, examples/)")
    p.add_argument("--out", help="folder for results.json, the CSVs, the scene it ran, report.md and the store")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


@command("run", "everything a scene file asks, into one folder", _run_arguments)
def _run(args):
    from reproduction import pipeline
    from reproduction.pipeline import report
    from reproduction.store import Store

    scene = Scene.load(args.scene)
    out = _output_path("--out", args.out)
    if out is not None and out.exists() and not out.is_dir():
        raise InputError(f"--out {args.out}: exists and is not a folder")
    if scene.needs_finite_elements:
        try:
            importlib.import_module("reproduction.fem.axisymmetric.model")
        except ImportError as err:
            raise _needs_fem("run (the scene asks for finite elements)", err) from None
        _answer_from_rank_0()
    store = Store(None if out is None else out / "store")
    answers = pipeline.run(scene, store, quiet=args.quiet)
    if out is not None:
        report.write(out, scene, answers)
        _draw_report(out, args.quiet)
    return pipeline.printable(answers)


def _draw_report(out: Path, quiet: bool) -> None:
    """The report's figures are drawn by `figures.report` in its own process (reproduction/ does no plotting);
    without the figures package the report keeps its tables and says so."""
    import importlib.util

    try:  # the figures package is the repository's, importable from its root (not installed with reproduction)
        found = importlib.util.find_spec("figures.report") is not None
    except ModuleNotFoundError:
        found = False
    if not found:
        if not quiet:
            print("note: the report's figures were not drawn: the figures package is not importable here (run "
                  "from the repository's root); the tables and CSVs are written", file=sys.stderr)
        return
    done = subprocess.run([sys.executable, "-m", "figures.report", str(out)], capture_output=True, text=True)
    if done.returncode != 0 and not quiet:
        print(f"warning: the report's figures were not drawn: {done.stderr.strip().splitlines()[-1:]}",
              file=sys.stderr)


# --- the program -------------------------------------------------------------------------------------------------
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
        try:
            text = json.dumps(data, allow_nan=False) if args.json else None
        except ValueError:
            raise ConvergenceError("the answer holds a number that is not finite (a solver failed silently)") from None
    except (InputError, ConvergenceError) as err:
        print(f"error: {err}".replace("\n", " "), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: finished results are kept in the store; the same command resumes from them",
              file=sys.stderr)
        return 130
    if args.json:
        print(text)
    else:
        _print_plain(data)
    return 0
