#!/usr/bin/env bash
# Builds target/fmu/PumaPlant.fmu and target/fmu/PumaController.fmu (release binaries,
# modelDescription.xml, documentation/index.html).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet -p puma-plant -p puma-controller
cargo run --release --quiet -p fmu-pack
if [[ -x .venv/bin/python ]]; then .venv/bin/python examples/build_ssp.py; fi
