PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP_RUN := $(VENV)/.stamp-run
STAMP_TEST := $(VENV)/.stamp-test
OUT ?= out/demo

# The locks: every package, direct and transitive, at one version with its hashes, for
# CPython 3.11 on Linux x86-64. locks/run.txt is the core (make run), locks/test.txt the core
# with every extra the tests need (make test); run.txt is resolved under test.txt's versions,
# so the two agree on every package they share.
LOCK_RUN := locks/run.txt
LOCK_TEST := locks/test.txt
LOCK_BUILD := locks/build.in
PIP_LOCKED := $(BIN)/python -m pip install --quiet --require-hashes --no-deps
EDITABLE := $(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .

# make lock: the lock tool, itself pinned, in a venv of its own
UV_VERSION := 0.13.15
TOOLS := .venv-tools
UV_COMPILE := $(TOOLS)/bin/uv pip compile --quiet --generate-hashes --python-version 3.11 \
	--python-platform x86_64-manylinux_2_28 $(LOCK_UPGRADE)

# make test-latest: the newest versions pyproject.toml's ranges allow, in a venv of its own
LATEST := .venv-latest

.PHONY: run test install clean bench lock lock-upgrade test-latest drift

$(BIN)/python:
	$(PY) -m venv $(VENV)

$(STAMP_RUN): pyproject.toml $(LOCK_RUN) | $(BIN)/python
	$(PIP_LOCKED) -r $(LOCK_RUN)
	$(EDITABLE)
	touch $@

$(STAMP_TEST): pyproject.toml $(LOCK_TEST) | $(BIN)/python
	$(PIP_LOCKED) -r $(LOCK_TEST)
	$(EDITABLE)
	touch $@ $(STAMP_RUN)

install: $(STAMP_RUN)

run: $(STAMP_RUN)
	$(BIN)/hqcnbv run --scene S1 --planner hqc --seed 0 --max-views 40 --coverage 0.95 --out $(OUT)
	@echo "outputs: $(OUT)/episode.json  $(OUT)/episode.png"

test: $(STAMP_TEST)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 $(BIN)/pytest -n 2

$(TOOLS)/bin/uv:
	$(PY) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet uv==$(UV_VERSION)

# after a change to pyproject.toml's dependencies: keeps every pin that still fits
lock: $(TOOLS)/bin/uv
	$(UV_COMPILE) --extra test pyproject.toml $(LOCK_BUILD) -o $(LOCK_TEST)
	$(UV_COMPILE) pyproject.toml $(LOCK_BUILD) -c $(LOCK_TEST) -o $(LOCK_RUN)

# every package to the newest version the ranges allow (then make test)
lock-upgrade:
	$(MAKE) lock LOCK_UPGRADE=--upgrade

# make drift: the packages whose newest allowed version differs from its pin in the test lock
# (prints them; exits 1 when there are any, 0 when the newest allowed versions are the locked ones)
drift: $(TOOLS)/bin/uv
	$(UV_COMPILE) --upgrade --no-header --no-annotate --extra test pyproject.toml $(LOCK_BUILD) \
		-o .drift-newest.txt
	@grep -hoE '^[A-Za-z0-9._-]+==[^ ;\\]+' $(LOCK_TEST) | sort > .drift-locked.txt
	@grep -hoE '^[A-Za-z0-9._-]+==[^ ;\\]+' .drift-newest.txt | sort > .drift-latest.txt
	@rm -f .drift-newest.txt; status=0; \
	diff .drift-locked.txt .drift-latest.txt > .drift-diff.txt || status=1; \
	sed -nE 's/^> /newer allowed: /p' .drift-diff.txt; rm -f .drift-*.txt; exit $$status

test-latest:
	rm -rf $(LATEST)
	$(PY) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -e '.[test]'
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 $(LATEST)/bin/pytest -n 2

bench: $(STAMP_RUN)
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) $(TOOLS) $(LATEST) build dist *.egg-info src/*.egg-info
