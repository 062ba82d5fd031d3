#!/usr/bin/env bash
# The whole test suite, on a fresh machine: installs what it needs, builds in release mode and
# runs every Rust and Python test. Usage: ./run_tests.sh
set -euo pipefail
cd "$(dirname "$0")"

# each section's header says how long the suite has run so far (the whole suite's aim: 15 min)
section() { echo "== [$(date -u -d @"$SECONDS" +%M:%S)] $*"; }

section "toolchain"
cargo --version
python3 --version

section "Python environment for the FMU tests (.venv: fmpy, pytest, numpy, matplotlib)"
if [ ! -x .venv/bin/python ]; then
    if ! python3 -m venv .venv; then
        # Debian's python3 splits venv out into its own package
        rm -rf .venv
        (apt-get install -y -q python3-venv || (apt-get update -q && apt-get install -y -q python3-venv))
        python3 -m venv .venv
    fi
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/requirements.txt

section "style: rustfmt, clippy and rustdoc (warnings are errors)"
for c in rustfmt clippy; do
    cargo "${c/rustfmt/fmt}" --version >/dev/null 2>&1 || rustup component add "$c"
done
cargo fmt --all --check
cargo clippy --workspace --all-targets --release -- -D warnings
# the API docs render: no broken or ambiguous links, no HTML-like text (units in brackets would be links)
# (--release: the dependencies' metadata are clippy's, not built again)
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --quiet

section "Rust: build and test the workspace (release)"
# (the libraries' unit tests, the integration tests and the doc tests; clippy has already
# compiled every target, the examples and benches included; the binaries hold no unit tests, which
# fea_offline/tests/layering.rs checks, so their test harnesses are not built). The FMU crates'
# tests run once, in fmu/build_and_test.sh, on the packaged FMUs.
TESTS=(--release --workspace --lib --tests
    --exclude fmi2_shell --exclude fmi3_shell --exclude ring_fmu --exclude tire_set_fmu)
cargo test "${TESTS[@]}" --no-run
section "Rust: run the tests"
cargo test "${TESTS[@]}"
cargo test --release --workspace --doc

if [ -x fmu/build_and_test.sh ]; then
    section "FMU: package, load from Rust, fmpy tests"
    fmu/build_and_test.sh
fi

section "Python package ringtire: the wheel (maturin, on the workspace's build), installed into the venv, pytest"
# the FMUs go into the wheel (ringtire.fmu_path)
mkdir -p python/pysrc/ringtire/fmu
cp target/fmu/RigidRingTire.fmu target/fmu/RigidRingTire3.fmu python/pysrc/ringtire/fmu/
CARGO_TARGET_DIR="$PWD/target" .venv/bin/maturin build --release -m python/Cargo.toml -i .venv/bin/python
WHEEL="$(ls -t target/wheels/ringtire-*.whl | head -1)"
.venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$WHEEL"
.venv/bin/python -m pytest python/tests -q

section "all tests passed"
