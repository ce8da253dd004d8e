#!/usr/bin/env bash
# Runs every test of the project on this machine, setting it up first if needed:
#   bash tests/run_all.sh            everything (CI runs exactly this)
#   bash tests/run_all.sh --quick    the edit-test loop: every crate's unit tests and a short
#                                    closed loop through both FMUs (see tests/README.md)
set -euo pipefail
cd "$(dirname "$0")/.."
quick=false
case "${1:-}" in
    "") ;;
    --quick) quick=true ;;
    *) echo "usage: bash tests/run_all.sh [--quick]" >&2; exit 2 ;;
esac
# The system packages first (the build needs libclang); the Python environment installs
# while cargo builds.
bash .ci/setup --system
bash .ci/setup --python > .venv-setup.log 2>&1 &
python_setup=$!
# The win64 tools (apt) and DLLs (fmu/build_win64.sh: its own toolchain and target
# directory) install and build beside the main build: that build is mostly one long serial
# chain (the standard library, then puma in one codegen unit), which the main build's second
# core absorbs. fmu/build.sh below finds them fresh (or reports why there are none).
bash fmu/build_win64.sh > .win64-build.log 2>&1 &
win64_build=$!
export PATH="$PWD/.venv/bin:$PATH"

# One compiled profile (release) and one cargo selection for every build: the FMUs, the
# sidecar, the Rust master, clippy's build scripts and every test binary share one build of
# the dependencies. The builds the tests start themselves (fmu/build.sh, the sidecar) use
# the same selection through PUMA_CARGO_SELECTION and so find everything fresh.
export PUMA_CARGO_SELECTION="--workspace --all-targets"
started=$SECONDS
step() { echo "== $* ($((SECONDS - started)) s)"; }

step "formatting"
cargo fmt --all --check

step "build (release: FMUs, sidecar, master, tests)"
# shellcheck disable=SC2086
cargo build --release --quiet $PUMA_CARGO_SELECTION
if ! wait "$python_setup"; then cat .venv-setup.log >&2; exit 1; fi
rm -f .venv-setup.log
wait "$win64_build" || true  # fmu/build.sh runs it again: a no-op, or the same error
rm -f .win64-build.log
bash fmu/build.sh

if $quick; then
    step "unit tests of every crate"
    cargo test --release --quiet --workspace --lib --bins
    step "a short closed loop through both FMUs (Rust master and fmpy against the native loop)"
    cargo test --release --quiet -p puma-cosim --test agreement
    python -m pytest -q tests/masters/test_fmpy_and_rust_masters.py -k "rust_master_run_equals_the_fmpy_run"
    step "done (quick: no clippy, integration tests, reference data or other pytest tests)"
    exit 0
fi

step "Python lints (ruff check, ruff format --check)"
# One configuration for every Python file of the checkout: examples/pyproject.toml.
ruff check --quiet --config examples/pyproject.toml .
ruff format --check --quiet --config examples/pyproject.toml .

step "reference data (Pinocchio, roboticstoolbox-python, scipy)"
# The generators are modules of the tests' package (tests.reference), run from this root.
if ! python -m tests.reference.stamp check; then
    # Stale: regenerate. In CI a stale committed file is an error, not a silent rebuild.
    python -m tests.reference.make_core_reference
    if [[ "${CI:-}" == "true" ]]; then
        echo "error: tests/data was stale (see above); regenerated it: commit tests/data" >&2
        exit 1
    fi
fi

step "cargo test"
cargo test --release --quiet --workspace
# puma-cosim as the main job builds it (without its FMI master, examples/run_study.sh): its
# unit tests. Test binaries only: target/release/puma-cosim stays the whole master.
cargo test --release --quiet -p puma-cosim --no-default-features --lib --bins

# Clippy checks the workspace beside pytest, which leaves a core mostly idle; the tests find
# everything built (PUMA_BUILT) and need no cargo while clippy holds the build directory.
step "lints (clippy over the release build, beside pytest)"
# shellcheck disable=SC2086
{
    cargo clippy --release --quiet $PUMA_CARGO_SELECTION -- -D warnings &&
        cargo clippy --release --quiet -p puma-cosim --no-default-features --all-targets -- -D warnings
} > .clippy.log 2>&1 &
clippy=$!
export PUMA_BUILT=1
status=0
step "pytest"
python -m pytest -q tests || status=$?
if ! wait "$clippy"; then
    echo "clippy failed:" >&2
    status=1
fi
cat .clippy.log
rm -f .clippy.log

# The speed figures of this machine, measured in the same run on both sides and printed (the
# README's tables come from the full-size commands; a figure is not a pass/fail criterion). The
# limit script still fails when the two paths' cells differ.
step "speed figures: the Rust master against the native loop (cargo bench master_cost)"
# The bench binary of the build above (release profile, same selection: nothing to rebuild).
# shellcheck disable=SC2086
bench=$(cargo build --release --quiet $PUMA_CARGO_SELECTION --message-format=json |
    python -c 'import json, sys
for m in map(json.loads, sys.stdin):
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "master_cost" and m.get("executable"):
        print(m["executable"])')
if [[ -n $bench ]]; then
    "$bench" 21 || status=1
else
    echo "tests/run_all.sh: cargo built no master_cost bench" >&2
    status=1
fi
step "speed figures: the campaign at its limit, before and after (reduced envelope and Monte Carlo)"
python -m pumaftc.campaign.limit --reduced || status=1
step "done"
exit "$status"
