"""Ctrl-C anywhere in a command is reported as an interrupt (exit 130, one line), never as a missing library nor
as a silent death: while the finite-element stack loads, while gmsh loads and meshes, and in a solver."""

import importlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from reproduction.cli import flags
from reproduction.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
DETECT = [sys.executable, "-m", "reproduction", "detect", "--td", "0.9", "--te", "1", "--V", "0.3", "--mesh",
          "coarse"]


def test_an_import_interrupted_in_a_library_is_an_interrupt_and_a_missing_one_an_input_error(monkeypatch):
    """A library interrupted in its initialisation raises ImportError (petsc4py: "initialization failed"): with
    SIGINT noted meanwhile it is a KeyboardInterrupt; without, the message names Debian's packages."""
    def interrupted(name):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.1)  # the handler runs here, between bytecodes
        raise ImportError("initialization failed")

    monkeypatch.setattr(importlib, "import_module", interrupted)
    # Python's handler, as in a terminal (a suite run as a background job inherits SIGINT ignored)
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            try:
                flags.load_fem("petsc4py.PETSc", "detect")
            except ImportError:
                pytest.fail("the ImportError of an interrupted import was not turned into an interrupt")
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, inherited)

    def missing(name):
        raise ImportError("No module named 'dolfinx'")

    monkeypatch.setattr(importlib, "import_module", missing)
    with pytest.raises(InputError, match="detect needs Debian's python3-dolfinx.*No module named 'dolfinx'"):
        flags.load_fem("dolfinx", "detect")


def sigint_default() -> None:
    """SIGINT at its default, as under a terminal (`preexec_fn` of a child: a suite run as a background job inherits
    it ignored, and Python then installs no KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt_when_loaded(command: list[str], library: str, delay: float = 0.0) -> tuple[int, str]:
    """Run `command` (with SIGINT at its default, whatever this process inherited), send SIGINT `delay` s after
    `library` appears in its memory map (the moment that library loads), and return (exit code, stderr)."""
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               preexec_fn=sigint_default)
    deadline = time.monotonic() + 120.0
    try:
        while process.poll() is None and time.monotonic() < deadline:
            try:
                if library in Path(f"/proc/{process.pid}/maps").read_text():
                    break
            except OSError:
                break
            time.sleep(0.002)
        assert process.poll() is None, f"{command[3]} ended before {library} loaded"
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    return process.returncode, err


@pytest.mark.fem
@pytest.mark.parametrize("library, delay", [("libpetsc", 0.0), ("libgmsh", 0.0), ("libslepc", 1.0)])
def test_ctrl_c_during_a_finite_element_command_exits_130_with_the_interrupt_line(library, delay):
    """libpetsc: the stack loading (an interrupted initialisation raised ImportError: "needs Debian's ..."); libgmsh:
    gmsh loading its library (SIGINT was the default there: the process died without a word); later: the solver."""
    pytest.importorskip("dolfinx", reason="the finite elements need Debian's python3-dolfinx")
    code, err = interrupt_when_loaded(DETECT, library, delay)
    lines = err.strip().splitlines()
    assert code == 130, (code, err[-500:])
    assert lines and lines[-1].startswith("interrupted:") and "Traceback" not in err and "Debian" not in err
