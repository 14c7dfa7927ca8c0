#!/usr/bin/env bash
# The firmware check: builds the Cortex-M4F firmware, runs it under QEMU (mps2-an386), reports
# flash and the core's share of it, and runs the no-panic check build.
# Usage: scripts/firmware.sh         (from anywhere; exits non-zero on any failure)
# Env:   RATEFUSE_SKIP_SETUP=1       skip installing the target, llvm-tools and QEMU
#        RATEFUSE_ALLOW_PANIC_PATHS=1  report reachable panics in the core without failing
set -euo pipefail
cd "$(dirname "$0")/../crates/firmware"

step() { printf '\n==> %s\n' "$*"; }
target=thumbv7em-none-eabihf
out=target/$target/release

if [ "${RATEFUSE_SKIP_SETUP:-0}" != 1 ]; then
  step "setup: rustup target, llvm-tools, qemu-system-arm"
  rustup target add "$target" >/dev/null
  rustup component add llvm-tools >/dev/null 2>&1 || rustup component add llvm-tools
  if ! command -v qemu-system-arm >/dev/null; then
    sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends qemu-system-arm
  fi
fi
root=$(cd ../.. && pwd)
bin="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin"

step "build and run the firmware under QEMU (cargo run --release)"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
set +e
cargo run --release --locked --target "$target" 2>&1 | tee "$log"
run_status=${PIPESTATUS[0]}
set -e
grep -q '^check=pass$' "$log" || run_status=${run_status/#0/1}
# the replay proof: every tick's f32 results on the MCU have the bits of the same stream run
# in f32 on the host (build.rs), the bits that data/outputs_f32.csv holds and that
# python/tests/test_stream.py replays through ratefuse.Stream
bitwise_status=0
grep -q 'bitwise_host_f32=equal$' "$log" || bitwise_status=1

step "flash and RAM (llvm-size)"
cargo build --release --locked --target "$target" --bins
"$bin/llvm-size" "$out/ratefuse-firmware" "$out/footprint" "$out/empty"
text() { "$bin/llvm-size" "$1" | awk 'NR == 2 { print $1 }'; }
bss() { "$bin/llvm-size" "$1" | awk 'NR == 2 { print $3 }'; }
core_flash=$(( $(text "$out/footprint") - $(text "$out/empty") ))
echo "core_flash_bytes=$core_flash (footprint minus empty: the streaming API and all it reaches)"
echo "core_static_ram_bytes=$(( $(bss "$out/footprint") - $(bss "$out/empty") )) (the stream's state, windows included)"
if [ "$core_flash" -le 49152 ]; then echo "budget_core_flash_48k=met"; else echo "budget_core_flash_48k=missed"; fi
if [ "$core_flash" -le 32768 ]; then echo "budget_core_flash_32k=met"; else echo "budget_core_flash_32k=missed"; fi

step "no-panic check: the footprint binary with a panic handler that calls an undefined symbol"
panic_status=0
if cargo build --release --locked --target "$target" --features panic-check --bin footprint 2>"$log"; then
  echo "no_panic=pass: no panic path is reachable from the streaming API"
else
  if grep -q ratefuse_core_has_a_reachable_panic_path "$log"; then
    echo "no_panic=fail: panic paths are reachable; their call sites:"
    cargo build --release --locked --target "$target" --bin footprint 2>/dev/null
    ("$bin/llvm-objdump" -d -C --no-show-raw-insn "$out/footprint" \
      | grep -E 'bl?\s+0x[0-9a-f]+ <(core::panicking|core::slice::index|core::option|core::result)' \
      | awk '{ sub(":", "", $1); print "0x" $1 }' || true) \
      | while read -r addr; do
          site=$(addr2line -e "$out/footprint" -i -f -C "$addr" 2>/dev/null \
            | paste - - | grep -m1 -E 'crates/core/' | awk '{ print $NF " (" $1 ")" }' || true)
          # sites outside the core are the panic machinery itself (panic_fmt, the handler)
          [ -z "$site" ] || echo "  $addr ${site#"$root/"}"
        done
  else
    cat "$log"
  fi
  [ "${RATEFUSE_ALLOW_PANIC_PATHS:-0}" = 1 ] || panic_status=1
fi

step "summary"
echo "firmware run: $([ "$run_status" = 0 ] && echo pass || echo "fail ($run_status)")"
echo "bitwise equal to the host's f32 stream: $([ "$bitwise_status" = 0 ] && echo pass || echo fail)"
echo "no-panic check: $([ "$panic_status" = 0 ] && echo pass || echo fail)"
[ "$run_status" = 0 ] && [ "$bitwise_status" = 0 ] && [ "$panic_status" = 0 ]
