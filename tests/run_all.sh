#!/usr/bin/env bash
# Runs every test of the project on this machine, setting it up first if needed:
#   bash tests/run_all.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
export PATH="$PWD/.venv/bin:$PATH"

echo "== formatting and lints"
cargo fmt --all --check
cargo clippy --workspace --all-targets --quiet -- -D warnings

echo "== reference data (Pinocchio, roboticstoolbox-python, scipy)"
python tests/reference/make_core_reference.py

echo "== cargo test"
cargo test --workspace --quiet

if compgen -G "tests/test_*.py" >/dev/null; then
    echo "== pytest"
    python -m pytest -q tests
fi
