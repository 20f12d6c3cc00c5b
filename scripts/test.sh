#!/usr/bin/env bash
# Set up everything the tests need and run all of them: the Rust crates (cargo test), the
# Python package with its compiled extension (pytest, which also runs every gallery example
# as shown: tests/test_examples.py) and the documentation build (Sphinx, warnings as errors;
# the gallery pages without executing the examples a second time). Works from a fresh
# clone, and prints how long each phase took.
# Everything is installed into its own virtual environment, .venv-test (override with
# GOALASSIST_TEST_VENV); a .venv of yours is left as it is. pytest runs on all cores
# (pytest-xdist; GOALASSIST_TEST_JOBS=1 runs it serially) and prints the ten slowest tests.
set -euo pipefail
cd "$(dirname "$0")/.."
phase() { echo "test.sh: $1 done at ${SECONDS} s"; }
VENV="${GOALASSIST_TEST_VENV:-.venv-test}"
JOBS="${GOALASSIST_TEST_JOBS:-$(nproc 2>/dev/null || echo 2)}"
python3 -m venv "$VENV"
"$VENV"/bin/python -m pip install -q --upgrade pip
# Builds goalassist._core (release) with maturin and installs the test, peer, docs and cluster (Dask) extras.
"$VENV"/bin/python -m pip install -q -e ".[test,peers,docs,cluster]"
phase "install (the extension's release build included)"
# The Rust tests in the release profile the extension was built with. The binding crate is in
# the selection (it has no tests) so that its dependencies' features unify as in the maturin
# build: nalgebra, num-traits and simba are then the extension's build, not compiled again.
# The criterion benches' crate has no tests; building its example would compile criterion
# and its dependencies (serde, regex, clap) for nothing (`cargo bench` builds them).
cargo test --release --workspace --exclude goalassist-benches
phase "cargo test"
# Tests that share an expensive session fixture run in one worker (tests/conftest.py groups them).
"$VENV"/bin/python -m pytest -q -n "$JOBS" --dist loadgroup --durations=10 "$@"
phase "pytest"
"$VENV"/bin/python -m sphinx -W --keep-going -q -b html -D plot_gallery=0 docs docs/_build/html
phase "sphinx"
echo "docs: docs/_build/html/index.html"
