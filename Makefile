# The two commands a newcomer needs: `make figures` and `make test`. Both set up everything first.
PY := .venv/bin/python
PYTEST_ARGS ?=
# The default suite on two workers (pytest-xdist): tests that share a computed fixture in one worker, the costliest
# groups first (tests/conftest.py).
TEST_JOBS ?= 2
# Form-compilation caches stay outside the repository.
export XDG_CACHE_HOME ?= $(HOME)/.cache

.PHONY: setup test test-slow test-durations figures bench archive docs clean

setup:
	@bash scripts/setup.sh

test: setup
	$(PY) -m pytest -n $(TEST_JOBS) --dist loadgroup $(PYTEST_ARGS)

# The durations of the last `make test` (pytest's cache) as tests/durations.json: the groups' order on a fresh clone.
test-durations:
	$(PY) -c "import json, pathlib; d = json.loads(pathlib.Path('.pytest_cache/v/reproduction/durations').read_text()); \
	pathlib.Path('tests/durations.json').write_text(json.dumps(dict(sorted(d.items())), indent=0) + '\n')"

test-slow: setup
	$(PY) -m pytest -m slow

figures: setup
	$(PY) -m figures

bench: setup
	$(PY) -m benchmarks

archive: figures
	$(PY) -m figures.archive

# The documentation site (Sphinx + MyST), warnings as errors, into docs/_build/html.
docs: setup
	$(PY) -m sphinx -b html -W --keep-going -q docs docs/_build/html

clean:
	rm -rf figures/out dist .pytest_cache docs/_build
