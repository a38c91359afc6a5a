"""tests/conftest.py's groups reach pytest-xdist: under `--dist loadgroup` the tests that share a module fixture
run in one worker, under one `@group` suffix, and the durations kept in pytest's cache are keyed by the bare ids."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("xdist")
HERE = Path(__file__).resolve().parent

SHARING = '''
import pytest

@pytest.fixture(scope="module")
def shared():
    return 1

@pytest.mark.parametrize("k", range(4))
def test_sharing(shared, k):
    assert shared == 1

@pytest.mark.parametrize("k", range(4))
def test_alone(k):
    assert k >= 0
'''


def test_tests_sharing_a_module_fixture_run_in_one_worker_under_one_group(tmp_path):
    shutil.copy(HERE / "conftest.py", tmp_path / "conftest.py")
    (tmp_path / "test_sharing.py").write_text(SHARING)
    done = subprocess.run([sys.executable, "-m", "pytest", "-n", "2", "--dist", "loadgroup", "-v", "-o", "addopts=",
                           "test_sharing.py"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:]
    ran = re.findall(r"\[(gw\d)\].*PASSED (\S+)", done.stdout)
    sharing = {(worker, nodeid.split("@")[1]) for worker, nodeid in ran if "test_sharing[" in nodeid}
    assert len(ran) == 8 and all("@" in nodeid for _, nodeid in ran)
    assert len(sharing) == 1  # one worker, one group
    kept = json.loads((tmp_path / ".pytest_cache/v/reproduction/durations").read_text())
    assert sorted(kept) == sorted(nodeid.split("@")[0] for _, nodeid in ran)
