#!/usr/bin/env bash
# Builds target/fmu/PumaPlant.fmu and target/fmu/PumaController.fmu (release binaries,
# modelDescription.xml, documentation/index.html) and target/fmu/PumaSystem.ssp.
#
# PUMA_CARGO_SELECTION (set by tests/run_all.sh, e.g. "--workspace --all-targets") makes this
# build the same package selection as the caller's own build: cargo then finds everything
# fresh, where a narrower selection would resolve other dependency features and rebuild.
# PUMA_BUILT=1 (tests/run_all.sh, after its build) skips cargo: it only packs.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${PUMA_BUILT:-}" != 1 ]]; then
    # shellcheck disable=SC2086  # the selection is a list of cargo arguments
    cargo build --release --quiet ${PUMA_CARGO_SELECTION:--p puma-plant-fmu -p puma-controller-fmu -p fmu-pack}
fi
"${CARGO_TARGET_DIR:-target}/release/fmu-pack"
if [[ -x .venv/bin/python ]]; then .venv/bin/python examples/build_ssp.py; fi
