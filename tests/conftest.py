"""The suite's shared set-up: the helpers of tests/ (such as `strategies`) importable from every test folder, the
groups that `make test` hands to its parallel workers (pytest-xdist, `--dist loadgroup`), and the gallery run.

The groups follow the fixtures: tests that share a fixture of the suite wider than a test (module, class, package
or session scope, such as a module's computed branches or the gallery run) are one group, so that it is computed
once, in one worker; every other test is a group of its own, free to run on either worker.  A test that requests
a session fixture while it runs (`request.getfixturevalue`) names it with the mark `shares("name")`.  The workers
take the groups costliest first (the durations of the last run, kept in pytest's cache, else those of
tests/durations.json), so that a long group does not start last.
"""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

HERE = Path(__file__).resolve().parent
#: The durations of a run (seconds per test id), the order's fallback where pytest's cache has none.
DURATIONS = HERE / "durations.json"
CACHE_KEY = "reproduction/durations"
#: The cost of a test of unknown duration: finite-element tests are the long ones.
UNKNOWN, UNKNOWN_FEM = 1.0, 20.0


def _shared_keys(item) -> list[tuple]:
    """What `item` shares with other tests: each fixture of the suite (not of pytest or a plugin) wider than a test
    that it uses, directly or through other fixtures, named with the instance it gets (its module, class, package
    or the session); and each session fixture named by a `shares` mark (one a test requests while it runs)."""
    keys = [(name, "") for mark in item.iter_markers("shares") for name in mark.args]
    for name in item.fixturenames:
        defs = item._fixtureinfo.name2fixturedefs.get(name)
        if not defs or not defs[-1].baseid or defs[-1].scope == "function":
            continue
        scope = defs[-1].scope
        instance = {"session": "", "package": str(Path(str(item.path)).parent), "module": str(item.path),
                    "class": f"{item.path}::{getattr(item.cls, '__name__', '')}"}[scope]
        keys.append((name, instance))
    return keys


def groups(items) -> dict[str, str]:
    """{test id: group name}: the tests joined by the fixtures they share (`_shared_keys`), each other test alone."""
    parent = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for item in items:
        for key in _shared_keys(item):
            parent[find(key)] = find(item.nodeid)
        find(item.nodeid)
    names = {}
    for item in items:  # a group is named by its first test's file and a number
        root = find(item.nodeid)
        names.setdefault(root, f"{Path(str(item.path)).name}:{len(names)}")
    return {item.nodeid: names[find(item.nodeid)] for item in items}


def known_durations(config) -> dict[str, float]:
    """Seconds per test id: tests/durations.json, updated by the last runs kept in pytest's cache."""
    known = json.loads(DURATIONS.read_text()) if DURATIONS.exists() else {}
    cache = getattr(config, "cache", None)
    if cache is not None:
        known.update(cache.get(CACHE_KEY, {}))
    return known


@pytest.hookimpl(tryfirst=True)  # before xdist's own hook, which reads the marks into the test ids (`id@group`)
def pytest_collection_modifyitems(config, items):
    """Each test marked with its group; under xdist the groups ordered costliest first (a stable sort: the tests of
    a group keep their order)."""
    group_of = groups(items)
    for item in items:
        item.add_marker(pytest.mark.xdist_group(group_of[item.nodeid]))
    if not hasattr(config, "workerinput"):
        return
    known = known_durations(config)
    cost = {}
    for item in items:
        guess = UNKNOWN_FEM if item.get_closest_marker("fem") else UNKNOWN
        cost[group_of[item.nodeid]] = cost.get(group_of[item.nodeid], 0.0) + known.get(item.nodeid, guess)
    items.sort(key=lambda item: -cost[group_of[item.nodeid]])


#: The durations of this run, gathered by the process that reports it (None in an xdist worker).
_RUN: dict[str, float] | None = None


def pytest_sessionstart(session):
    global _RUN
    _RUN = None if hasattr(session.config, "workerinput") else {}


def test_id(nodeid: str) -> str:
    """The test id without the `@group` suffix that `--dist loadgroup` gives it."""
    head, _, group = nodeid.rpartition("@")
    return head if head and "::" not in group and "]" not in group else nodeid


def pytest_runtest_logreport(report):
    """The duration of each test: its set-up, call and tear-down."""
    if _RUN is not None:
        nodeid = test_id(report.nodeid)
        _RUN[nodeid] = _RUN.get(nodeid, 0.0) + report.duration


def pytest_sessionfinish(session):
    """The durations of this run kept in pytest's cache, over those of the earlier runs."""
    cache = getattr(session.config, "cache", None)
    if _RUN and cache is not None:
        known = cache.get(CACHE_KEY, {})
        known.update({nodeid: round(seconds, 3) for nodeid, seconds in _RUN.items()})
        cache.set(CACHE_KEY, known)


@pytest.fixture(scope="session")
def gallery_run(tmp_path_factory) -> Path:
    """Every gallery script run once (gallery/run_all.py, two at a time): the folder holding, per script,
    `<stem>.png` (its figure), `<stem>.txt` (what it printed), `<stem>.err` and `<stem>.json` (exit code, seconds)."""
    import importlib.util

    gallery = Path(__file__).resolve().parents[1] / "gallery"
    spec = importlib.util.spec_from_file_location("_gallery_run_all", gallery / "run_all.py")
    runner = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(runner)
    out = tmp_path_factory.mktemp("gallery")
    runner.run_scripts(runner.examples(gallery), out, workers=2)
    return out


@pytest.fixture(scope="session")
def paper_store(tmp_path_factory):
    """One results store for the session's runs of the paper's scenes (the claims, the figures a test builds), so
    that a scene that two test files read is computed once (their tests are then one group, in one worker)."""
    from reproduction.store import Store

    return Store(tmp_path_factory.mktemp("paper-store"))
