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
FMU_CRATES=(fmi2_shell fmi3_shell ring_fmu tire_set_fmu)
EXCLUDE=()
for c in "${FMU_CRATES[@]}"; do EXCLUDE+=(--exclude "$c"); done
TESTS=(--release --workspace --lib --tests "${EXCLUDE[@]}")
# the JSON messages name each test binary (the diagnostics are rendered on stderr as usual)
cargo test "${TESTS[@]}" --no-run --message-format=json-render-diagnostics > target/test_build.json

section "Rust: run the tests"
# The FE regeneration (fea_offline/tests/regenerate_quick.rs, ≈ 5 min on 2 cores) runs beside
# everything after it, from the binary the build above made (so that the cargo test below can
# run every other target without it), in its package's directory as cargo test runs it; its
# output is shown, and its failure fails the suite, at the end.
REGEN_BIN="$(python3 -c '
import json, sys
for line in open(sys.argv[1]):
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "regenerate_quick" and m.get("executable"):
        print(m["executable"])
' target/test_build.json)"
[ -x "$REGEN_BIN" ] || { echo "run_tests.sh: no regenerate_quick test binary in the build" >&2; exit 1; }
rm -f target/regenerate_quick.rc
(cd fea_offline && "$REGEN_BIN" > ../target/regenerate_quick.log 2>&1; echo $? > ../target/regenerate_quick.rc) &
REGEN_PID=$!
trap 'kill "$REGEN_PID" 2>/dev/null || true' EXIT
# every other test target of the same packages (cargo metadata lists them, so a new test file runs too)
mapfile -t OTHER_TESTS < <(cargo metadata --format-version 1 --no-deps | python3 -c '
import json, sys
excluded = set(sys.argv[1:])
names = set()
for p in json.load(sys.stdin)["packages"]:
    if p["name"] in excluded:
        continue
    names.update(t["name"] for t in p["targets"] if "test" in t["kind"] and t["name"] != "regenerate_quick")
for n in sorted(names):
    print("--test"); print(n)
' "${FMU_CRATES[@]}")
cargo test --release --workspace --lib "${OTHER_TESTS[@]}" "${EXCLUDE[@]}"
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

section "Rust: the FE regeneration test (run beside the sections above)"
wait "$REGEN_PID" || true
cat target/regenerate_quick.log
[ "$(cat target/regenerate_quick.rc 2>/dev/null)" = "0" ] || { echo "run_tests.sh: fea_offline/tests/regenerate_quick.rs failed" >&2; exit 1; }

section "all tests passed"
