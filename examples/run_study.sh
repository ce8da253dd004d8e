#!/usr/bin/env bash
# The main job on a fresh machine: installs what it needs (the main job's system packages and
# the package's venv, not the test tools), builds the FMUs (linux64), the Rerun sidecar and the
# Rust master in one cargo build, runs the paper study and says where the report is.
#   bash examples/run_study.sh [puma-study options, e.g. --workers 2 or --scheduler tcp://host:8786]
# The archives it builds carry linux64 binaries only; `bash fmu/build.sh` adds win64.
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS
step() { echo "== $* ($((SECONDS - started)) s)"; }

step "system packages"
bash .ci/setup --main --system
# The venv installs while cargo builds (it needs no build, the build no venv).
{ bash .ci/setup --main --python && echo "== the venv was ready at $((SECONDS - started)) s"; } > .venv-setup.log 2>&1 &
python_setup=$!
step "build (release: both FMUs, the sidecar, the Rust master)"
# One selection for the whole build, also for fmu/build.sh: every crate is built once.
export PUMA_CARGO_SELECTION="-p puma-plant-fmu -p puma-controller-fmu -p fmu-pack -p puma-logger -p puma-cosim"
# shellcheck disable=SC2086  # the selection is a list of cargo arguments
cargo build --release --quiet $PUMA_CARGO_SELECTION
if ! wait "$python_setup"; then cat .venv-setup.log >&2; exit 1; fi
tail -n 1 .venv-setup.log
rm -f .venv-setup.log
PUMA_BUILT=1 bash fmu/build.sh --linux64
step "the study"
.venv/bin/puma-study "$@"
step "done"
echo "report: $PWD/out/study/report.md"
