#!/usr/bin/env bash
# Fuzzing with cargo-fuzz (libFuzzer) on the nightly toolchain; targets in fuzz/, described in
# docs/fuzzing.md.
#
# Usage:
#   scripts/fuzz.sh [SECONDS] [TARGET...]   fuzz each TARGET (default: all) for SECONDS
#                                           (default 600), one at a time; new inputs go to
#                                           fuzz/corpus/<target>, crashes to fuzz/artifacts/
#   scripts/fuzz.sh --smoke                 replay every committed corpus and regression input,
#                                           then fuzz each target for ~10 s (the test command)
#   scripts/fuzz.sh --list                  the targets
#
# Env:
#   FUZZ_SMOKE_SECONDS=N    seconds per target in the smoke's fuzzing phase (default 10)
#   RATEFUSE_FUZZ_SKIP=ids  skip the checks of open findings (comma-separated ids from
#                           docs/fuzzing.md, or `all`); by default every check runs
#
# Installs what is missing: the nightly toolchain (minimal profile) and cargo-fuzz.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGETS=(kernel estimators streaming recording_csv profile_toml)
RSS_LIMIT_MB=2048

say() { printf '==> %s\n' "$*"; }
die() { printf 'fuzz.sh: error: %s\n' "$*" >&2; exit 1; }

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; }

setup() {
  command -v rustup >/dev/null || die "rustup is not installed (needed for the nightly toolchain)"
  if ! rustup toolchain list | grep -q '^nightly'; then
    say "installing the nightly toolchain (minimal profile)"
    rustup toolchain install nightly --profile minimal ||
      die "could not install the nightly toolchain"
  fi
  if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    say "installing cargo-fuzz"
    cargo install cargo-fuzz --locked || die "could not install cargo-fuzz"
  fi
  say "$(cargo +nightly --version); $(cargo +nightly fuzz --version)"
}

is_target() {
  local t
  for t in "${TARGETS[@]}"; do [ "$t" = "$1" ] && return 0; done
  return 1
}

build_all() {
  say "building the fuzz targets (cargo +nightly fuzz build; artefacts in fuzz/target)"
  cargo +nightly fuzz build || die "the fuzz targets do not build"
}

# Fuzzes one target for $2 seconds; extra arguments are corpus directories (the first one
# receives new inputs; default fuzz/corpus/<target>).
fuzz_one() {
  local t=$1 secs=$2
  shift 2
  say "fuzzing $t for ${secs}s"
  cargo +nightly fuzz run "$t" "$@" -- \
    -max_total_time="$secs" -rss_limit_mb="$RSS_LIMIT_MB" -print_final_stats=1
}

smoke() {
  local secs=${FUZZ_SMOKE_SECONDS:-10} t0 failed=() t dirs d n scratch
  t0=$(date +%s)
  build_all
  scratch=$(mktemp -d)
  # expanded now: the variable is local, gone when the EXIT trap runs
  trap "rm -rf '$scratch'" EXIT
  for t in "${TARGETS[@]}"; do
    dirs=()
    for d in "fuzz/corpus/$t" "fuzz/regressions/$t"; do
      [ -d "$d" ] && [ -n "$(ls -A "$d")" ] && dirs+=("$d")
    done
    if [ ${#dirs[@]} -gt 0 ]; then
      n=$(find "${dirs[@]}" -type f | wc -l)
      say "replaying $n inputs of $t (${dirs[*]})"
      # -runs=0: run every input once, add nothing
      if ! cargo +nightly fuzz run "$t" "${dirs[@]}" -- -runs=0 -rss_limit_mb="$RSS_LIMIT_MB"; then
        failed+=("$t: a committed input fails (replay)")
        continue
      fi
    else
      say "no committed inputs for $t"
    fi
    # fuzz into a scratch corpus seeded by the committed one, so the tree stays clean
    mkdir -p "$scratch/$t"
    if ! fuzz_one "$t" "$secs" "$scratch/$t" "${dirs[@]}"; then
      failed+=("$t: fuzzing found a crash (fuzz/artifacts/$t/)")
    fi
  done
  say "smoke took $(($(date +%s) - t0))s"
  if [ ${#failed[@]} -gt 0 ]; then
    printf 'fuzz.sh: FAILED:\n' >&2
    printf '  %s\n' "${failed[@]}" >&2
    printf 'Reproduce: cargo +nightly fuzz run <target> <input>; open findings: docs/fuzzing.md\n' >&2
    exit 1
  fi
  say "smoke passed: every committed input replayed, every target fuzzed ${secs}s, no crash"
}

case "${1:-}" in
  -h | --help) usage; exit 0 ;;
  --list) printf '%s\n' "${TARGETS[@]}"; exit 0 ;;
  --smoke)
    [ $# -eq 1 ] || die "--smoke takes no further arguments"
    setup
    smoke
    ;;
  *)
    secs=600
    if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
      secs=$1
      shift
    fi
    [ "$secs" -gt 0 ] || die "SECONDS must be positive"
    chosen=("$@")
    [ ${#chosen[@]} -gt 0 ] || chosen=("${TARGETS[@]}")
    for t in "${chosen[@]}"; do
      is_target "$t" || die "unknown target '$t' (targets: ${TARGETS[*]})"
    done
    setup
    build_all
    for t in "${chosen[@]}"; do
      fuzz_one "$t" "$secs"
    done
    say "done: ${chosen[*]}, ${secs}s each"
    ;;
esac
