# The two commands a newcomer needs: `make figures` and `make test`. Both set up everything first.
PY := .venv/bin/python
PYTEST_ARGS ?=
# Form-compilation caches stay outside the repository.
export XDG_CACHE_HOME ?= $(HOME)/.cache

.PHONY: setup test test-slow figures bench archive clean

setup:
	@bash scripts/setup.sh

test: setup
	$(PY) -m pytest $(PYTEST_ARGS)

test-slow: setup
	$(PY) -m pytest -m slow

figures: setup
	$(PY) -m figures

bench: setup
	$(PY) -m benchmarks

archive: figures
	$(PY) -m figures.archive

clean:
	rm -rf figures/out dist .pytest_cache
