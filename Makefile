# The two commands a new user needs: `make demo` and `make test`. Both create .venv themselves.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
export MUJOCO_GL ?= egl

.PHONY: demo test test-fast lint bench clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,dev,ray,crosscheck,browser]'
	touch $@

demo: $(VENV)/.installed
	$(VENV)/bin/aprim run --out runs/demo
	@echo "open runs/demo/report.html"

# Two pytest workers (pytest-xdist; CI has 2 cores). `--dist loadgroup` keeps the tests of one
# xdist_group (the Ray ones) on one worker. `PYTEST_WORKERS=0 make test` runs in one process.
PYTEST_WORKERS ?= 2
XDIST := -n $(PYTEST_WORKERS) --dist loadgroup

test: $(VENV)/.installed
	$(PY) -m pytest -q $(XDIST)

test-fast: $(VENV)/.installed
	$(PY) -m pytest -q $(XDIST) -m "not slow and not crosscheck"

lint: $(VENV)/.installed
	$(PY) -m mypy
	$(PY) -m ruff check .

bench: $(VENV)/.installed
	for b in bench/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .hypothesis
