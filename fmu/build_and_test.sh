#!/usr/bin/env bash
# Build, package and test the RigidRingTire FMU (and the pass-through benchmark FMU).
#
#   bash fmu/build_and_test.sh [TARGET_DIR]        (from the repository root; default: target)
#
# Needs the Python venv with fmpy, pytest, numpy (python3 -m venv .venv &&
# .venv/bin/pip install fmpy pytest numpy matplotlib); override its interpreter with $PYTHON.
# Produces TARGET_DIR/fmu/RigidRingTire.fmu and TARGET_DIR/fmu/PassThrough.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET="${1:-target}"
case "$TARGET" in /*) ;; *) TARGET="$PWD/$TARGET" ;; esac
PYTHON="${PYTHON:-$PWD/.venv/bin/python}"
export CARGO_TARGET_DIR="$TARGET"

echo "== build (release): ring_fmu, passthrough_fmu"
cargo build --release -p ring_fmu -p passthrough_fmu

echo "== package"
"$TARGET/release/package" "$TARGET/fmu/RigidRingTire.fmu"
"$TARGET/release/package_passthrough" "$TARGET/fmu/PassThrough.fmu"

export RING_FMU="$TARGET/fmu/RigidRingTire.fmu"
export PASSTHROUGH_FMU="$TARGET/fmu/PassThrough.fmu"
export RING_DIRECT="$TARGET/release/ring_direct"

echo "== Rust: shell unit tests and the host test (libloading) on the packaged FMU"
cargo test --release -p fmi2_shell -p ring_fmu

echo "== Python: fmpy tests"
"$PYTHON" -m pytest tests/fmu -q
