#!/usr/bin/env bash
# Builds target/fmu/PumaPlant.fmu and target/fmu/PumaController.fmu (FMI 2.0: release binaries
# for linux64 and win64, modelDescription.xml, documentation/index.html), their FMI 3.0 twins
# target/fmu/fmi3/PumaPlant.fmu and PumaController.fmu (the same binaries under
# x86_64-linux and x86_64-windows, the FMI 3.0 modelDescription.xml, terminalsAndIcons.xml)
# and target/fmu/PumaSystem.ssp.
#   bash fmu/build.sh             linux64 and win64 (what the tests and CI check)
#   bash fmu/build.sh --linux64   linux64 only (the main job: no win64 tools, no win64 build)
#
# PUMA_CARGO_SELECTION (set by tests/run_all.sh, e.g. "--workspace --all-targets") makes this
# build the same package selection as the caller's own build: cargo then finds everything
# fresh, where a narrower selection would resolve other dependency features and rebuild.
# PUMA_BUILT=1 (tests/run_all.sh, after its build) skips cargo: it only packs.
# The win64 DLLs come from fmu/build_win64.sh (its own toolchain and target directory, so it
# runs even when PUMA_BUILT=1); a machine that cannot build them gets linux64-only archives
# and a line saying so, except in CI (CI=true), where that is an error.
set -euo pipefail
cd "$(dirname "$0")/.."
platforms=both
case "${1:-}" in
    "") ;;
    --linux64) platforms=linux64 ;;
    *) echo "usage: bash fmu/build.sh [--linux64]" >&2; exit 2 ;;
esac
target=${CARGO_TARGET_DIR:-target}
if [[ "${PUMA_BUILT:-}" != 1 ]]; then
    # shellcheck disable=SC2086  # the selection is a list of cargo arguments
    cargo build --release --quiet ${PUMA_CARGO_SELECTION:--p puma-plant-fmu -p puma-controller-fmu -p fmu-pack}
fi
win64=()
status=0
if [[ $platforms == both ]]; then
    bash fmu/build_win64.sh || status=$?
    if ((status == 0)); then
        win64=(--win64 "$target/win64/x86_64-pc-windows-gnu/release")
    elif ((status != 3)); then
        exit "$status"
    elif [[ "${CI:-}" == true ]]; then
        echo "fmu/build.sh: CI must build win64" >&2
        exit 1
    fi
fi
[[ $platforms == both ]] || echo "fmu/build.sh: the FMUs carry linux64 only (--linux64; bash fmu/build.sh adds win64)"
"$target/release/fmu-pack" "${win64[@]}"
# The .ssp (pumaftc.ssp, in the venv that .ci/setup --python installs).
if [[ -x .venv/bin/python ]]; then .venv/bin/python -m pumaftc.ssp; fi
