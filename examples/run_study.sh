#!/usr/bin/env bash
# The main job on a fresh machine: installs what it needs (the main job's system packages and
# the package's venv, not the test tools), builds the FMUs (linux64) and the run metrics'
# binary in one cargo build, runs the paper study and says where the report is.
#   bash examples/run_study.sh [--recordings] [puma-study options, e.g. --workers 2]
# By default the study runs without the Rerun sidecar (its build is most of the Rust build's
# time): the report's tables and figures, no recordings or viewer screenshots. --recordings
# also builds the sidecar (puma-logger) and installs the viewer, and every run is recorded.
# The archives it builds carry linux64 binaries only; `bash fmu/build.sh` adds win64.
set -euo pipefail
cd "$(dirname "$0")/.."
started=$SECONDS
step() { echo "== $* ($((SECONDS - started)) s)"; }
recordings=()
study_args=()
for arg in "$@"; do
    if [[ $arg == --recordings ]]; then recordings=(--recordings); else study_args+=("$arg"); fi
done

step "system packages"
bash .ci/setup --main "${recordings[@]}" --system
# The venv installs while cargo builds (it needs no build, the build no venv).
{ bash .ci/setup --main "${recordings[@]}" --python && echo "== the venv was ready at $((SECONDS - started)) s"; } > .venv-setup.log 2>&1 &
python_setup=$!
# One selection for the whole build, also for fmu/build.sh: every crate is built once. The
# study needs of puma-cosim only `metrics` (the run metrics of puma::metrics), which builds
# without its FMI master (the `fmi` crate: libclang, two thirds of the build).
selection="-p puma-plant-fmu -p puma-controller-fmu -p fmu-pack -p puma-cosim"
if ((${#recordings[@]})); then
    step "build (release: both FMUs, the run metrics, the sidecar)"
    selection+=" -p puma-logger"
else
    step "build (release: both FMUs, the run metrics)"
fi
export PUMA_CARGO_SELECTION="$selection --no-default-features"
# shellcheck disable=SC2086  # the selection is a list of cargo arguments
cargo build --release --quiet $PUMA_CARGO_SELECTION
if ! wait "$python_setup"; then cat .venv-setup.log >&2; exit 1; fi
tail -n 1 .venv-setup.log
rm -f .venv-setup.log
PUMA_BUILT=1 bash fmu/build.sh --linux64
# The foreign controller of examples/scenarios/11_foreign.toml (C, gcc against fmpy's headers).
.venv/bin/python examples/foreign/build.py --model PidDeg > /dev/null
step "the study"
if ((${#recordings[@]})); then
    .venv/bin/puma-study --recordings "${study_args[@]}"
else
    .venv/bin/puma-study --no-recordings "${study_args[@]}"
fi
step "done"
echo "report: $PWD/out/study/report.md"
