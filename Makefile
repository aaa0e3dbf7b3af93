# The two commands a new user runs (see README): `make demo` and `make test`.
# Each creates .venv, installs the pinned Python packages and builds the Rust extension.
# `make lint` checks formatting, clippy, ruff and mypy; `make wheel` builds dist/.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip
LOCK   := requirements/dev.lock
# what `make demo` needs: the build tool, numpy (the one runtime dependency) and the extras
# `cli` (click, rich) and `report` (matplotlib); `make test` installs the whole lock
RUNTIME_PKGS := maturin numpy click rich matplotlib

.PHONY: demo test test-rust test-python build lint wheel bench clean check-tools

check-tools:
	@command -v cargo >/dev/null 2>&1 || { echo "error: cargo not found: install a Rust toolchain (https://rustup.rs)" >&2; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 10))' || { echo "error: Python >= 3.10 is needed" >&2; exit 1; }

$(PY): | check-tools
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip

$(VENV)/.runtime: $(LOCK) | $(PY)
	$(PIP) install -q -c $(LOCK) $(RUNTIME_PKGS)
	touch $@

$(VENV)/.dev: $(LOCK) | $(PY)
	$(PIP) install -q -r $(LOCK)
	touch $@ $(VENV)/.runtime

build: $(VENV)/.runtime check-tools
	$(VENV)/bin/maturin develop --release -q

demo: build
	$(VENV)/bin/slerp demo

test: $(VENV)/.dev build test-rust test-python

# The Rust tests build in Cargo.toml's `test-fast` profile (release's semantics, unoptimised:
# about a tenth of `--release`'s compile time; the tests then run in seconds). `--release` is
# for the wheels, `make build` and the benches. `--lib --tests`: the unit and integration
# tests (the crate has no doctests); the examples and the criterion benches (`--features
# bench`) are not built here, `make lint`'s clippy --all-targets compiles them.
RUST_TEST_PROFILE ?= test-fast
test-rust: check-tools
	cargo test -p slerp-core --profile $(RUST_TEST_PROFILE) --lib --tests

# pytest on PYTEST_JOBS processes (pytest-xdist; 0 runs it in this process). `--dist loadgroup`
# keeps each `xdist_group` (the wheel's venvs, the browser tests, the Dask cluster) in one worker.
PYTEST_JOBS ?= 2
test-python: $(VENV)/.dev build browser blender gltf-validator
	$(PY) -m pytest -n $(PYTEST_JOBS) --dist loadgroup

# The browser of the report's end-to-end test (tests/test_report_browser.py): Debian's chromium,
# installed when /usr/bin/chromium is missing (as root, with apt-get; no browser download).
# If it cannot be installed: a loud message, and the test skips (it fails under CI=true).
# The Khronos glTF-Validator (npm package gltf-validator, pinned in tools/gltf-validator's
# package-lock.json): every glTF / GLB the tests write is validated with it
# (tests/gltf_validator.py). `npm ci` installs exactly the lock file (from npm's cache when
# offline); if node or the package is missing the validator tests skip (they fail under CI=true).
VALIDATOR := tools/gltf-validator
.PHONY: gltf-validator
gltf-validator: $(VALIDATOR)/node_modules/.package-lock.json

$(VALIDATOR)/node_modules/.package-lock.json: $(VALIDATOR)/package-lock.json
	@if command -v npm >/dev/null 2>&1; then \
	  cd $(VALIDATOR) && npm ci --no-audit --no-fund --prefer-offline -q || \
	  echo "!! npm ci failed: the glTF-Validator tests will be SKIPPED (FAIL under CI=true)" >&2; \
	else \
	  echo "!! npm not found: the glTF-Validator tests will be SKIPPED (FAIL under CI=true)" >&2; \
	fi

# Blender, whose own glTF importer imports what slerp writes (tests/test_blender_import.py,
# through tests/blender_probe.py): Debian's blender (3.4.1 in bookworm, its bundled
# io_scene_gltf2) and python3-numpy (the importer needs numpy in Blender's Python, the
# system's), installed when missing (as root, with apt-get; like chromium). If they cannot be
# installed: a loud message, and the Blender tests skip (they fail under CI=true).
.PHONY: blender
blender:
	@if { [ ! -x /usr/bin/blender ] || [ ! -d /usr/lib/python3/dist-packages/numpy ]; } && \
	    [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "installing Debian's blender and python3-numpy for the Blender import tests"; \
	  apt-get update -q >/dev/null && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
	    blender python3-numpy >/dev/null || true; \
	fi; \
	if [ ! -x /usr/bin/blender ] || [ ! -d /usr/lib/python3/dist-packages/numpy ]; then \
	  echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2; \
	  echo "!! blender / python3-numpy could not be installed (run as root:             !!" >&2; \
	  echo "!! apt-get install blender python3-numpy): the Blender import tests will be  !!" >&2; \
	  echo "!! SKIPPED (and FAIL under CI=true).                                         !!" >&2; \
	  echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2; \
	fi

# Long fuzzing of every reader (10^6 mutated files per format, 8 formats; FUZZ_CASES,
# FUZZ_SEED, FUZZ_JOBS): prints the counts by outcome and fails if any outcome is not a read
# or a FormatError (a SlerpError past the read). SIGINT / SIGTERM stop it with the summary
# of the cases done; progress goes to stderr once a minute.
FUZZ_CASES ?= 8000000
FUZZ_SEED  ?= 1
FUZZ_JOBS  ?= 2
.PHONY: fuzz
fuzz: build
	$(PY) tests/fuzz_readers.py --cases $(FUZZ_CASES) --seed $(FUZZ_SEED) --jobs $(FUZZ_JOBS)

# The PyTorch tests of tests/test_xp.py (skipped, with the reason shown, where PyTorch is
# missing). PyPI's Linux wheel of torch is its CUDA build: it pulls the nvidia-* packages
# (several GB) even to run on the CPU; PyPI has no CPU-only wheel for Linux, and no other
# index is used. TORCH_VERSION is the version tested.
TORCH_VERSION ?= 2.16.0
.PHONY: test-torch
test-torch: $(VENV)/.dev build
	$(PIP) install -q -c $(LOCK) torch==$(TORCH_VERSION)
	$(PY) -m pytest -p no:xdist -q tests/test_xp.py tests/test_xp_full.py -k torch -rs

# The exhaustive array-API sweep (tests/test_xp_full.py: every function alone in every
# namespace, eager JAX, jit and vmap per function, check_grads of order 2 per function, Track
# under jit for every extrapolation); make test runs the lean set, tests/test_xp.py.
.PHONY: test-xp-full
test-xp-full: $(VENV)/.dev build
	SLERP_XP_FULL=1 $(PY) -m pytest -p no:xdist -q tests/test_xp_full.py tests/test_xp.py -rs

.PHONY: browser
browser:
	@if [ ! -x /usr/bin/chromium ] && [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "installing Debian's chromium for the report's browser test"; \
	  apt-get update -q >/dev/null && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium \
	    >/dev/null || true; \
	fi; \
	if [ ! -x /usr/bin/chromium ]; then \
	  echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2; \
	  echo "!! chromium could not be installed (run as root: apt-get install chromium):  !!" >&2; \
	  echo "!! the report's browser test will be SKIPPED (and FAIL under CI=true).       !!" >&2; \
	  echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2; \
	fi

# The gates CI runs before the tests (.ci/run): formatting, clippy, ruff, mypy (strict on
# python/slerp, configured in pyproject.toml), the public signatures as users' type checkers
# see them (tests/typing: mypy --strict with warn_unused_ignores, and pyright, which runs on
# the system's node) and the stubs of the
# compiled module against the built module (stubtest; it imports the extension, hence build).
lint: $(VENV)/.dev check-tools build
	cargo fmt --all -- --check
	PYO3_PYTHON=$(abspath $(PY)) cargo clippy --all-targets --features slerp-core/bench -- -D warnings
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy
	$(VENV)/bin/mypy tests/typing
	$(VENV)/bin/pyright
	$(PY) -m mypy.stubtest slerp._core

# The abi3 wheel (one file for every CPython >= 3.10 on this platform) and the sdist, in dist/.
# tests/test_wheel.py installs such a wheel into a fresh venv with no Rust toolchain on PATH.
wheel: $(VENV)/.runtime check-tools
	$(VENV)/bin/maturin build --release --out dist --interpreter $(PY)
	$(VENV)/bin/maturin sdist --out dist

clean:
	rm -rf $(VENV) target dist python/slerp/_core*.so

# The benchmark against the peers (never part of the tests): installs the peers, runs
# bench/peers.py, bench/import_time.py, bench/small_calls.py, bench/input_forms.py (issue 30's
# input forms, N <= 64 batches and one-pair rows: bench/INPUT_FORMS.md) and bench/datasets.py (folders of
# files: jobs 1 / 2 / a Dask LocalCluster) and writes bench/RESULTS.md; bench/simplify.py
# (beside gltf-transform) writes bench/SIMPLIFY.md; bench/plant_feet.py bench/PLANT_FEET.md.
bench: $(VENV)/.dev build gltf-transform
	$(PIP) install -q -c requirements/bench.lock -r requirements/bench.lock
	$(PY) bench/peers.py --markdown bench/RESULTS.md
	$(PY) bench/import_time.py --markdown bench/RESULTS.md
	$(PY) bench/small_calls.py --markdown bench/RESULTS.md
	$(PY) bench/input_forms.py --markdown bench/INPUT_FORMS.md
	$(PY) bench/skeleton.py --threads 2 --markdown bench/SKELETON.md
	$(PY) bench/plant_feet.py --threads 2 --markdown bench/PLANT_FEET.md
	$(PY) bench/datasets.py --markdown bench/RESULTS.md
	$(PY) bench/simplify.py

# gltf-transform's CLI (npm package @gltf-transform/cli, pinned in tools/gltf-transform's
# package-lock.json), run by bench/simplify.py beside `slerp simplify` (its `resample`); only
# `make bench` installs it, never `make test`. Without npm the benchmark says so, loudly and
# in its gltf-transform column.
GLTF_TRANSFORM := tools/gltf-transform
.PHONY: gltf-transform
gltf-transform: $(GLTF_TRANSFORM)/node_modules/.package-lock.json

$(GLTF_TRANSFORM)/node_modules/.package-lock.json: $(GLTF_TRANSFORM)/package-lock.json
	@if command -v npm >/dev/null 2>&1; then \
	  cd $(GLTF_TRANSFORM) && npm ci --no-audit --no-fund --prefer-offline -q || \
	  echo "!! npm ci failed: bench/simplify.py will NOT RUN gltf-transform" >&2; \
	else \
	  echo "!! npm not found: bench/simplify.py will NOT RUN gltf-transform" >&2; \
	fi
