#!/usr/bin/env bash
# Build, package and test the RigidRingTire FMU, the RigidRingTireSet FMU (wheels on one
# deformable terrain) and the pass-through benchmark FMU.
#
#   bash fmu/build_and_test.sh [TARGET_DIR]        (from the repository root; default: target)
#
# Needs the Python venv with fmpy, pytest, numpy (python3 -m venv .venv &&
# .venv/bin/pip install fmpy pytest numpy matplotlib); override its interpreter with $PYTHON.
# Produces TARGET_DIR/fmu/RigidRingTire.fmu (FMI 2.0), TARGET_DIR/fmu/RigidRingTire3.fmu (FMI 3.0,
# the same binary), TARGET_DIR/fmu/RigidRingTireSet.fmu and TARGET_DIR/fmu/PassThrough.fmu.
set -euo pipefail
cd "$(dirname "$0")/.."
TARGET="${1:-target}"
case "$TARGET" in /*) ;; *) TARGET="$PWD/$TARGET" ;; esac
PYTHON="${PYTHON:-$PWD/.venv/bin/python}"
export CARGO_TARGET_DIR="$TARGET"

echo "== build (release): ring_fmu, tire_set_fmu, passthrough_fmu"
cargo build --release -p ring_fmu -p tire_set_fmu -p passthrough_fmu

echo "== package"
"$TARGET/release/package" "$TARGET/fmu/RigidRingTire.fmu"
"$TARGET/release/package3" "$TARGET/fmu/RigidRingTire3.fmu"
"$TARGET/release/package_tire_set" "$TARGET/fmu/RigidRingTireSet.fmu"
"$TARGET/release/package_tire_set3" "$TARGET/fmu/RigidRingTireSet3.fmu"
"$TARGET/release/package_passthrough" "$TARGET/fmu/PassThrough.fmu"

export RING_FMU="$TARGET/fmu/RigidRingTire.fmu"
export RING_FMU3="$TARGET/fmu/RigidRingTire3.fmu"
export PASSTHROUGH_FMU="$TARGET/fmu/PassThrough.fmu"
export RING_DIRECT="$TARGET/release/ring_direct"
export TIRE_SET_FMU="$TARGET/fmu/RigidRingTireSet.fmu"
export TIRE_SET_FMU3="$TARGET/fmu/RigidRingTireSet3.fmu"
export TIRE_SET_DIRECT="$TARGET/release/tire_set_direct"

echo "== Rust: shell unit tests, the host tests (libloading) and the boundary fuzz on the packaged FMUs"
cargo test --release -p fmi2_shell -p fmi3_shell -p ring_fmu -p tire_set_fmu

echo "== Python: fmpy tests"
"$PYTHON" -m pytest tests/fmu -q
