#!/usr/bin/env bash
# The one test command: sets up what a fresh machine lacks, then runs every check.
# Usage: scripts/test.sh            (from the repository root or anywhere)
# Env:   RATEFUSE_SKIP_SETUP=1      skip installing toolchains and packages
set -euo pipefail
t0=$(date +%s)
cd "$(dirname "$0")/.."

step() { printf '\n==> [%ss] %s\n' "$(( $(date +%s) - t0 ))" "$*"; }

if [ "${RATEFUSE_SKIP_SETUP:-0}" != 1 ]; then
  step "setup: rustup targets and components"
  rustup component add rustfmt clippy llvm-tools >/dev/null 2>&1 || rustup component add rustfmt clippy llvm-tools
  rustup target add thumbv7em-none-eabihf riscv32imac-unknown-none-elf >/dev/null
fi

step "cargo fmt --check"
cargo fmt --all -- --check

step "clippy (-D warnings)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "the core alone, no_std, for the MCU targets (no feature unification)"
cargo build -p ratefuse-core --no-default-features --release --target thumbv7em-none-eabihf --locked
cargo build -p ratefuse-core --no-default-features --release --target riscv32imac-unknown-none-elf --locked

step "cargo doc (-D warnings)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked

step "cargo test (release: the Monte Carlo tests are sized for optimised code)"
cargo test --workspace --release --locked

step "the Python package: venv, pip install ., ruff, mypy, stubtest, pytest"
scripts/python_env.sh

step "the firmware: Cortex-M4F under QEMU, f32 against the host's f64, no-panic link check"
scripts/firmware.sh

step "fuzz smoke: replay the committed corpus and regressions, fuzz each target briefly (nightly)"
scripts/fuzz.sh --smoke

printf '\nall checks passed in %ss\n' "$(( $(date +%s) - t0 ))"
