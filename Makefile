# The two commands a new user runs (see README): `make demo` and `make test`.
# Each creates .venv, installs the pinned Python packages and builds the Rust extension.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip
LOCK   := requirements/dev.lock
RUNTIME_PKGS := maturin numpy click rich matplotlib

.PHONY: demo test test-rust test-python build lint bench clean check-tools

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

test-rust: check-tools
	cargo test -p slerp-core --release

test-python: $(VENV)/.dev build browser
	$(PY) -m pytest

# The browser of the report's end-to-end test (tests/test_report_browser.py): Debian's chromium,
# installed when /usr/bin/chromium is missing (as root, with apt-get; no browser download).
# If it cannot be installed: a loud message, and the test skips (it fails under CI=true).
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

lint: $(VENV)/.dev
	cargo fmt --all -- --check
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(VENV) target python/slerp/_core*.so

# The benchmark against the peers (never part of the tests): installs the peers, runs
# bench/peers.py and writes bench/RESULTS.md.
bench: $(VENV)/.dev build
	$(PIP) install -q -c requirements/bench.lock -r requirements/bench.lock
	$(PY) bench/peers.py --markdown bench/RESULTS.md
	$(PY) bench/skeleton.py --threads 2 --markdown bench/SKELETON.md
