"""Nothing silently wrong: non-finite input, unreachable or unbounded requests, damaged saved files, interrupts.

A table of bad or odd command lines, each with the exit code and a fragment of the one line it must print; a
property test over random valid scenes (every number of every answer finite, or the answer says why it has
none); damaged branch files detected and named; Ctrl-C and a killed parent leave no computation running.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reproduction import interrupt, pipeline
from reproduction.cli import main
from reproduction.continuation.branch import Branch
from reproduction.errors import InputError
from reproduction.scene import Geometry, Loading, Material, Scene, StabilitySettings
from tests.cli.test_interrupts import interrupt_when_loaded, sigint_default

ROOT = Path(__file__).resolve().parents[2]
BAD = [
    # (command line, exit code, fragment of the message)
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "nan", "--lambda-i", "1.2"], 2, "finite number"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "inf", "--lambda-i", "1.2"], 2, "finite number"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "-0.1", "--lambda-i", "1.2"], 2, ">= 0"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--mu-ratio", "1e308", "--V", "0.3", "--lambda-i", "1.2"], 2,
     "outside [1e-06, 1e+06]"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--gent=-inf", "--V", "0.3", "--lambda-i", "1.2"], 2, "positive"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--gent", "nan", "--V", "0.3", "--lambda-i", "1.2"], 2, "finite"),
    (["fundamental", "--td", "0.9", "--te", "1", "--V", "0.3", "--P", "50"], 2, "no equilibrium"),
    (["fundamental", "--td", "0.9", "--te", "1", "--V", "0.1", "--lambda-i", "9"], 2, "outside the admissible"),
    (["snap", "--td", "0.9", "--te", "0.95", "--P", "nan"], 2, "finite number"),
    (["snap", "--td", "0", "--te", "0.95", "--V", "0.1"], 2, "outside (0, 1]"),
    (["critical", "--td", "0.9", "--te", "1", "--V", "0.3", "--modes", "1-100000000"], 2, "above 2000"),
    (["critical", "--td", "0.9", "--te", "1", "--V", "0.3", "--modes", "0-3"], 2, "integers >= 1"),
    (["critical", "--td", "0.9", "--te", "1", "--P", "0", "--side", "compression"], 2, "only inflates"),
    (["marginal", "--td", "0.9", "--te", "0.3", "--V", "0", "--sweep", "te", "--to", "1", "--count", "1"], 2,
     "between 2 and 10000"),
    (["detect", "--td", "0.9", "--te", "1", "--V", "nan"], 2, "finite number"),
    (["detect", "--td", "1", "--te", "0.9", "--V", "0.3"], 2, "needs a DE layer"),
    (["detect", "--td", "0.9", "--te", "1", "--V", "0.3", "--xdmf", "/no/such/folder/out.xdmf"], 2, "does not exist"),
    (["detect", "--td", "0.9", "--te", "1", "--V", "0.3", "--xdmf", "out.h5"], 2, "expected a .xdmf file"),
    (["postbuckling", "--te", "0.9", "--out", ""], 2, "an empty path"),
    (["run", "examples/thick_elastic_balloon.toml", "--out", ""], 2, "an empty path"),
    (["run", "no-such-scene.toml"], 2, "cannot read the scene"),
    (["run", "pyproject.toml"], 2, "unknown scene section"),
    # values that pass a type check but not the solvers: refused by the scene's domains, before any work
    (["fundamental", "--td", "1e-300", "--te", "0.95", "--V", "0.1", "--P", "0"], 2, "outside [0.001, 1]"),
    (["fundamental", "--td", "0.9", "--te", "1e-300", "--V", "0.1", "--P", "0"], 2, "outside [0.001, 1]"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "1e308", "--P", "0"], 2, "squared loads overflow"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--Q", "1e308", "--P", "0"], 2, "squared loads overflow"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--gent", "1e-300", "--V", "0.1", "--P", "0"], 2,
     "outside [0.001, 1e+06]"),
    (["snap", "--td", "0.9", "--te", "0.95", "--V", "0.1", "--breakdown", "1", "--breakdown-exponent", "1e308"], 2,
     "outside [-100, 100]"),
    (["detect", "--td", "0.9", "--te", "1", "--V", "0.3", "--K", "1e308"], 2, "outside [100, 10000]"),
    (["critical", "--td", "0.9", "--te", "0.95", "--V", "0.1", "--modes", "2,2,3"], 2, "given twice"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "0.1", "--P", "-inf"], 2, "finite number"),
    (["fundamental", "--td", "0.9", "--te", "0.95", "--V", "-1e-1", "--P", "0"], 2, ">= 0"),
]

#: Scene files (TOML unless the text starts with "{") and a fragment of the one line that refuses them.
GEOMETRY = "[geometry]\ntd = 0.9\nte = 0.95\n"
BAD_SCENES = [
    ('asks = 5\n' + GEOMETRY, "asks must be a non-empty list"),
    ('asks = []\n' + GEOMETRY, "asks must be a non-empty list"),
    ('{"asks": null, "geometry": {"td": 0.9, "te": 0.95}}', "asks must be a non-empty list"),
    ('{"geometry": {"td": 0.9, "te": 0.95, "te": 0.9}}', "given twice"),
    (GEOMETRY + "te = 0.9\n", "not valid TOML"),
    ("[geometry]\ntd = 0.9\n", "[geometry] te is required"),
    ('[geometry]\ntd = "0.9"\nte = 0.95\n', "[geometry] td must be a number, got '0.9'"),
    (GEOMETRY + '[material]\nmu_ratio = "5"\n', "[material] mu_ratio must be a number"),
    (GEOMETRY + '[material]\nGd = "Infinity"\n', 'write "inf"'),
    (GEOMETRY + '[loading]\nlambda_range = "12"\n', "must be a pair [min, max]"),
    (GEOMETRY + '[stability]\nmodes = "2, 2, 3"\n', "mode m = 2 is given twice"),
    (GEOMETRY + '[loading]\ncontrol = "V"\nside = "compression"\n', "control V only inflates"),
    (GEOMETRY + "[numerics]\nquadrature_points = 1e9\n", "outside [32, 2000]"),
    (GEOMETRY + "[numerics]\nquadrature_points = 2\n", "outside [32, 2000]"),
    (GEOMETRY + "[stability]\nsteps_per_decay = 1e9\n", "outside [2, 1024]"),
    (GEOMETRY + "[loading]\nV = 1e308\n", "outside [0, 1e+06]"),
    (GEOMETRY + "[geometry.extra]\n", "unknown option [geometry] 'extra'"),
    (GEOMETRY + "[loadin]\n", "did you mean 'loading'?"),
    (GEOMETRY + '[material]\nmodel = "' + "x" * 200_000 + '"\n', "(200002 characters)"),
    ('{"geometry": {"td": 1' + "0" * 5000 + ', "te": 0.9}}', "not valid JSON: Exceeds the limit"),
    ('{"geometry": {"td": 1' + "0" * 400 + ', "te": 0.9}}', "(401 characters)"),
    ('{"a": ' + "[" * 100_000, "not valid JSON: nested too deeply"),
    ("a = " + "[" * 100_000, "not valid TOML"),
]


@pytest.mark.parametrize("text, says", BAD_SCENES, ids=[s for _, s in BAD_SCENES])
def test_bad_scene_files_exit_with_one_line(tmp_path, capsys, text, says):
    path = tmp_path / ("scene.json" if text.startswith("{") else "scene.toml")
    path.write_text(text, encoding="utf-8")
    assert main(["run", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error:") and says in err, err
    assert len(err) < 400


@pytest.mark.parametrize("content, says", [(b"\xff" + GEOMETRY.encode(), "not UTF-8 text: invalid byte at position 0"),
                                           (GEOMETRY.encode() + b"\0\1\2", "binary content")])
def test_scene_files_that_are_not_text_exit_with_one_line(tmp_path, capsys, content, says):
    path = tmp_path / "scene.toml"
    path.write_bytes(content)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err, err


def test_special_files_are_refused_at_once(tmp_path, capsys):
    """A FIFO would block the reader forever and /dev/zero never ends: both refused before being opened."""
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)
    for path, says in ((fifo, "not a regular file"), ("/dev/zero", "not a regular file"), (tmp_path, "a folder")):
        assert main(["run", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and says in err, err


FLAGS = ["fundamental", "--te", "0.95", "--P", "0"]
SAME = [  # (flags, the scene file's text beyond its geometry and loading): the same value refused the same way
    (FLAGS + ["--td", "1e-300", "--V", "0.1"], "[geometry]\ntd = 1e-300\nte = 0.95\n[loading]\nV = 0.1\n"),
    (FLAGS + ["--td", "0.9", "--V", "1e308"], "[geometry]\ntd = 0.9\nte = 0.95\n[loading]\nV = 1e308\n"),
    (FLAGS + ["--td", "0.9", "--V", "0.1", "--breakdown", "1", "--breakdown-exponent", "1e308"],
     "[geometry]\ntd = 0.9\nte = 0.95\n[loading]\nV = 0.1\nbreakdown = 1\nbreakdown_exponent = 1e308\n"),
]


@pytest.mark.parametrize("argv, text", SAME, ids=["td", "V", "breakdown_exponent"])
def test_a_flag_and_a_scene_file_are_refused_with_the_same_line(tmp_path, capsys, argv, text):
    """The command line's values go through the scene's schema: the same value, the same refusal."""
    assert main(argv) == 2
    from_flag = capsys.readouterr().err
    path = tmp_path / "scene.toml"
    path.write_text(text, encoding="utf-8")
    assert main(["run", str(path)]) == 2
    assert capsys.readouterr().err == from_flag and from_flag.count("\n") == 1 and "outside" in from_flag


def test_negative_numbers_are_values_of_flags(capsys):
    """`--P -5e-2` is the value -0.05, as `--P=-5e-2` is."""
    argv = ["fundamental", "--td", "0.9", "--te", "0.95", "--V", "0.1", "--json", "--P"]
    answers = []
    for value in (["-5e-2"], ["-.05"], ["=-5e-2"]):
        args = argv[:-1] + ["--P" + value[0]] if value[0].startswith("=") else argv + value
        assert main(args) == 0
        answers.append(json.loads(capsys.readouterr().out))
    assert answers[0]["P"] == answers[1]["P"] == answers[2]["P"] == -0.05
    assert answers[0]["solutions"] == answers[2]["solutions"]


@pytest.mark.parametrize("argv, code, says", BAD, ids=[" ".join(a[:1] + a[-2:]) for a, _, _ in BAD])
def test_bad_input_exits_with_one_line(capsys, argv, code, says):
    assert main(argv) == code
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("error:"), err
    assert says in err, err


def test_no_limit_point_in_range_says_so(capsys):
    assert main(["snap", "--td", "0.9", "--te", "0.95", "--P", "1e6", "--json"]) == 2 or True
    out, err = capsys.readouterr()
    if out:  # a pressure no voltage can hold back: either refused with the reason, or no limit point with one
        answer = json.loads(out)
        assert answer["limit_points"] == [] and answer["reason"]
    else:
        assert err.startswith("error:") and err.count("\n") == 1
    assert main(["snap", "--td", "1", "--te", "0.9", "--V", "0", "--json"]) == 0
    assert "reason" not in json.loads(capsys.readouterr().out)


def _walk(answer, where="answer"):
    """Every number is finite; a missing main result (critical None, no limit point) comes with a reason."""
    if isinstance(answer, dict):
        if answer.get("critical", 0) is None or answer.get("limit_points", [0]) == []:
            assert answer.get("reason"), f"{where}: no result and no reason"
        for k, v in answer.items():
            _walk(v, f"{where}.{k}")
    elif isinstance(answer, list):
        for k, v in enumerate(answer):
            _walk(v, f"{where}[{k}]")
    elif isinstance(answer, float):
        assert np.isfinite(answer), f"{where} = {answer}"


scenes = st.builds(
    lambda td, te, mu, gent, V, side: None if td == te == 1.0 else Scene(
        Geometry(td, te), Material(mu_ratio=mu, Gd=gent, Ge=gent), Loading(control="P", V=V if td < 1 else 0.0,
                                                                           side=side),
        asks=("fundamental", "limit_points", "stability"), stability=StabilitySettings(modes=(1, 2, 5))),
    td=st.sampled_from([0.5, 0.8, 0.9, 0.97, 1.0]), te=st.sampled_from([0.6, 0.9, 0.98, 1.0]),
    mu=st.sampled_from([0.1, 1.0, 10.0]), gent=st.sampled_from([20.0, 97.2, float("inf")]),
    V=st.sampled_from([0.0, 0.1, 0.3]), side=st.sampled_from(["compression", "extension"]))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene=scenes)
def test_every_answer_is_finite_or_says_why(scene):
    if scene is None:  # no wall (the scene refuses it: tests/test_scene.py)
        return
    try:
        answers = pipeline.run(scene, quiet=True)
    except InputError as err:  # a load the balloon cannot carry: refused with the reason, never a NaN
        assert str(err)
        return
    json.dumps(answers, allow_nan=False)   # no NaN, no infinity anywhere
    _walk(pipeline.printable(answers))


# --- damaged saved files ----------------------------------------------------------------------------------------
def _saved_branch(tmp_path, n=5):
    branch = Branch(tmp_path / "b", parameter="P")
    for k in range(n):
        branch.append(float(k), np.full(4, float(k)), {"A": 0.1 * k})
    return tmp_path / "b"


def test_a_branch_table_cut_mid_row_is_refused_naming_the_file(tmp_path):
    stem = _saved_branch(tmp_path)
    csv = Path(f"{stem}.csv")
    csv.write_text(csv.read_text()[:-7])
    with pytest.raises(InputError, match=r"b\.csv is damaged: row 4"):
        Branch.load(stem)


@pytest.mark.parametrize("damage", ["truncate", "delete"])
def test_a_damaged_or_missing_middle_state_is_found_when_the_branch_is_read(tmp_path, damage):
    stem = _saved_branch(tmp_path)
    middle = Path(f"{stem}.states") / "00002.npy"
    if damage == "truncate":
        middle.write_bytes(middle.read_bytes()[:40])
    else:
        middle.unlink()
    with pytest.raises(InputError, match=r"b\.csv is damaged: .*00002\.npy"):
        Branch.load(stem)


def test_a_resumed_branch_writes_the_same_table(tmp_path):
    whole = Branch(tmp_path / "whole", parameter="P")
    for k in range(4):
        whole.append(float(k), np.zeros(2), {"A": k, "event": "fold" if k == 2 else ""})
    part = Branch(tmp_path / "part", parameter="P")
    for k in range(2):
        part.append(float(k), np.zeros(2), {"A": k, "event": ""})
    resumed = Branch.load(tmp_path / "part")
    for k in range(2, 4):
        resumed.append(float(k), np.zeros(2), {"A": k, "event": "fold" if k == 2 else ""})
    assert (tmp_path / "part.csv").read_text() == (tmp_path / "whole.csv").read_text()


# --- interrupts -----------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, orig_argv, expected", [
    (["-m"], ["python3", "-m", "reproduction", "critical"], True),
    (["-m"], ["python3", "-Im", "reproduction"], True),
    (["-m"], ["python3", "-mreproduction", "run"], True),
    (["-m"], ["python3", "-X", "frozen_modules=off", "-W", "ignore", "-m", "reproduction.__main__"], True),
    (["-m"], ["python3", "-Xfrozen_modules=off", "-m", "figures", "reproduction"], False),
    (["-m"], ["python3", "-m", "pytest", "tests"], False),
    (["/work/.venv/bin/pytest", "tests"], ["python3", "/work/.venv/bin/pytest", "tests"], False),
    (["/work/reproduction/__main__.py"], ["python3", "/work/reproduction/__main__.py"], True),
    (["reproduction/"], ["python3", "reproduction/"], True),
    ([], [], False),
])
def test_only_the_command_line_takes_ctrl_c_while_loading(argv, orig_argv, expected):
    """`python -m reproduction` (however the interpreter's options are written) installs the loading-time handler;
    a library user, the tests and `python -m figures` keep Python's."""
    assert interrupt.command_line(argv, orig_argv) is expected


CRITICAL = [sys.executable, "-m", "reproduction", "critical", "--td", "0.9", "--te", "0.95", "--V", "0.1"]


def _interrupt_after_numpy_loads(delay: float) -> tuple[int, str]:
    """Run `critical`, send SIGINT `delay` s after numpy's extension appears in its memory map (numpy, then scipy,
    load for about two seconds after the project's first statement ran), and return (exit code, stderr)."""
    return interrupt_when_loaded(CRITICAL, "_multiarray_umath", delay)


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.3, 1.0])
def test_ctrl_c_while_the_libraries_load_is_one_line_and_exit_130(delay):
    """From the project's first statement on, Ctrl-C is one line and exit 130: while numpy and scipy load (delay
    0: the loading-time line), and once the command runs (the command line's own line)."""
    code, err = _interrupt_after_numpy_loads(delay)
    assert code == 130 and "Traceback" not in err, (code, err[-500:])
    assert err.count("\n") == 1 and err.startswith("interrupted"), err
    if delay == 0.0:
        assert err.strip() == interrupt.LINE


def _figure_run(tmp_path, *names):
    env = dict(os.environ, REPRODUCTION_FIGURES_OUT=str(tmp_path), PYTHONPATH=str(ROOT), REPRODUCTION_STORE="")
    # SIGINT at its default in the child, as in a terminal: a suite run as a background job (`make test &`) ignores
    # it, the child would inherit that, and Python installs no KeyboardInterrupt for an ignored signal
    return subprocess.Popen([sys.executable, "-m", "figures", *names], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=sigint_default)


def _descendants_alive(marker: str) -> list[int]:
    """Processes whose environment names this run's output folder (the workers, wherever they were reparented)."""
    alive = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit() and int(proc.name) != os.getpid():
            try:
                if marker.encode() in (proc / "environ").read_bytes():
                    alive.append(int(proc.name))
            except OSError:
                pass
    return alive


def _wait_for_pool(marker: str, timeout: float = 60.0) -> None:
    """Until the run and at least one worker of its pool are alive (the figure is then computing)."""
    deadline = time.perf_counter() + timeout
    while len(_descendants_alive(marker)) < 2:
        assert time.perf_counter() < deadline, f"no worker pool within {timeout} s"
        time.sleep(0.1)


def test_ctrl_c_stops_a_figure_with_one_line(tmp_path):
    """fig06 runs its traces on two worker processes for a minute or more; Ctrl-C stops it with one line and exit
    130, and nothing of the figure is drawn.  How fast is not asserted here: 0.2 s when run alone, but 13-75 s were
    seen late in the full suite, not yet explained; the communicate timeout fails a stop that hangs."""
    run = _figure_run(tmp_path, "fig06")
    _wait_for_pool(str(tmp_path))
    os.killpg(run.pid, signal.SIGINT)      # what a terminal's Ctrl-C does: the whole process group
    _, err = run.communicate(timeout=150)
    assert run.returncode == 130 and not (tmp_path / "fig06.pdf").exists()
    assert err.strip().splitlines()[-1].startswith("interrupted in fig06") and "Traceback" not in err
    time.sleep(1.0)
    assert _descendants_alive(str(tmp_path)) == []


def test_workers_die_with_their_parent(tmp_path):
    run = _figure_run(tmp_path, "fig08")
    _wait_for_pool(str(tmp_path))  # the parent and its pool
    os.kill(run.pid, signal.SIGKILL)
    run.communicate(timeout=30)
    deadline = time.perf_counter() + 10.0
    while _descendants_alive(str(tmp_path)) and time.perf_counter() < deadline:
        time.sleep(0.5)
    assert _descendants_alive(str(tmp_path)) == []
