#!/usr/bin/env bash
# The main job on a fresh machine: sets up the environment, builds the FMUs and the Rerun
# sidecar, runs the paper study and says where the report is.
#   bash examples/run_study.sh [study.py options, e.g. --workers 2 or --scheduler tcp://host:8786]
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
bash fmu/build.sh
cargo build --release --quiet -p puma-logger -p puma-cosim
.venv/bin/python examples/study.py "$@"
echo "report: $PWD/out/study/report.md"
