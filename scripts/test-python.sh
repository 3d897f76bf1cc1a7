#!/usr/bin/env bash
# The Python package's tests: builds the wheel (maturin, release) into a throwaway virtual environment
# with the pinned test dependencies (ripser.py, Crocoddyl 3.2.1 with Pinocchio 4.0.0, scipy, pytest)
# and runs pytest. `MOM_BIN` (the `mom` release binary, for the file-compatibility test) defaults to
# target/release/mom, which `cargo test --workspace --release` builds.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
venv="$(mktemp -d "${TMPDIR:-/tmp}/mom-py-test.XXXXXX")"
trap 'rm -rf "$venv"' EXIT
"$PYTHON" -m venv "$venv"
# The package and its `test` extra (pinned in crates/memory-of-motion-py/pyproject.toml).
"$venv/bin/python" -m pip install --quiet "./crates/memory-of-motion-py[test]"
export MOM_BIN="${MOM_BIN:-$PWD/target/release/mom}"
cd crates/memory-of-motion-py
"$venv/bin/python" -m pytest -q -p no:cacheprovider tests
