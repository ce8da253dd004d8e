#!/usr/bin/env bash
# Builds the win64 DLLs of both FMUs (x86_64-pc-windows-gnu; and of the test fixture
# fmi2-panic-toy, for tests/platforms/test_win64.py) into
# ${CARGO_TARGET_DIR:-target}/win64/x86_64-pc-windows-gnu/release/, for fmu/build.sh:
# Debian's rustc/cargo 1.96 (rustc-web, cargo-web in /usr/bin) rebuild the standard library
# from rust-web-src (-Z build-std, allowed by RUSTC_BOOTSTRAP=1) and link with mingw-w64.
# A target directory of its own keeps the rustup toolchain's builds in target/ untouched.
#
# Installs the packages it needs as root (.ci/setup --win64). Exit status 3, with the reason
# in one line on stderr, when this machine cannot build win64 (not root, packages missing).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! reason=$(bash .ci/setup --win64 2>&1); then
    echo "fmu/build.sh: no win64 DLLs, the FMUs carry linux64 only (${reason//$'\n'/; })" >&2
    exit 3
fi
[[ -z $reason ]] || echo "$reason"
RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 \
    CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-target}/win64" \
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
    /usr/bin/cargo build --release --quiet --locked -p puma-plant-fmu -p puma-controller-fmu -p fmi2-panic-toy \
    --target x86_64-pc-windows-gnu -Z build-std=std,panic_unwind
