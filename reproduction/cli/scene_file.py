"""The `run` command: everything a scene file asks, into one folder (docs/scenes.md)."""

from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
from pathlib import Path

from reproduction import pipeline
from reproduction.cli.flags import answer_from_rank_0, command, needs_fem, output_path
from reproduction.errors import InputError
from reproduction.pipeline import report
from reproduction.scene import Scene
from reproduction.store import Store


def _run_arguments(p):
    p.add_argument("scene", help="a scene file (.toml or .json; docs/scenes.md, examples/)")
    p.add_argument("--out", help="folder for results.json, the CSVs, the scene it ran, report.md and the store")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


@command("run", "everything a scene file asks, into one folder", _run_arguments)
def _run(args):
    scene = Scene.load(args.scene)
    out = output_path("--out", args.out)
    if out is not None and out.exists() and not out.is_dir():
        raise InputError(f"--out {args.out}: exists and is not a folder")
    if scene.needs_finite_elements:
        try:
            importlib.import_module("reproduction.fem.axisymmetric.model")
        except ImportError as err:
            raise needs_fem("run (the scene asks for finite elements)", err) from None
        answer_from_rank_0()
    store = Store(None if out is None else out / "store")
    answers = pipeline.run(scene, store, quiet=args.quiet)
    if out is not None:
        report.write(out, scene, answers)
        _draw_report(out, args.quiet)
    return pipeline.printable(answers)


def _draw_report(out: Path, quiet: bool) -> None:
    """The report's figures are drawn by `figures.report` in its own process (reproduction/ does no plotting);
    without the figures package the report keeps its tables and says so."""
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

