#!/usr/bin/env bash
# Every test of the project, in one command (what `.ci/run` runs after formatting and lints):
# the Cargo tests, the Python package's tests (wheel built into a throwaway venv), and the SLURM
# job-array path against a real single-node SLURM cluster started on this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() { echo "test-all: $1 done after ${SECONDS} s"; }
cargo test --workspace --release
stage "cargo test"
scripts/test-python.sh
stage "python package"
# The sharded generation on a real single-node SLURM (installs slurm-wlm and munge when missing; root).
scripts/slurm/ci-test.sh target/release/mom
stage "slurm"
