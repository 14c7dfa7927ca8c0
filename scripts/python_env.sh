#!/usr/bin/env bash
# The Python package's checks, as a fresh user would meet them:
#   1. a virtual environment at .venv (made if missing),
#   2. the test packages of pyproject.toml's `test` extra, installed with pip,
#   3. `pip install .` (pip fetches maturin into an isolated build environment and builds the
#      extension module with cargo), then `import ratefuse` from outside the repository,
#   4. ruff (lint and format check), mypy --strict on the package, mypy's stubtest on the
#      stubs of ratefuse._native, and pytest (python/tests).
# Exits non-zero on the first failure. Needs python3 (3.9 or newer) and a Rust toolchain
# (rustup's cargo on PATH or in ~/.cargo/bin).
#
# Usage: scripts/python_env.sh            (from anywhere)
# Env:   RATEFUSE_SKIP_SETUP=1             skip step 2 (the test packages are already there)
#        PYTHON=python3.X                  the interpreter that makes the venv (default python3)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

step() { printf '\n==> %s\n' "$*"; }

if ! command -v cargo >/dev/null 2>&1 && [ -x "$HOME/.cargo/bin/cargo" ]; then
  export PATH="$HOME/.cargo/bin:$PATH"
fi

venv="$root/.venv"
py="$venv/bin/python"
if [ ! -x "$py" ]; then
  step "creating $venv"
  base=${PYTHON:-python3}
  if ! "$base" -m venv "$venv"; then
    # Debian and Ubuntu ship venv's pip bootstrap separately
    rm -rf "$venv"
    if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
      ver=$("$base" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
      apt-get update -qq
      apt-get install -y -qq "python$ver-venv" >/dev/null || apt-get install -y -qq python3-venv >/dev/null
      "$base" -m venv "$venv"
    else
      echo "python_env.sh: '$base -m venv' failed; install the venv module (python3-venv)" >&2
      exit 1
    fi
  fi
fi

if [ "${RATEFUSE_SKIP_SETUP:-0}" != 1 ]; then
  step "test packages (pyproject.toml [project.optional-dependencies] test)"
  # read the list from pyproject.toml, so it is written in one place
  mapfile -t reqs < <("$py" - <<'EOF'
import re
try:
    import tomllib
    with open("pyproject.toml", "rb") as f:
        print("\n".join(tomllib.load(f)["project"]["optional-dependencies"]["test"]))
except ImportError:  # Python < 3.11: the block is a plain list of quoted strings
    text = open("pyproject.toml").read()
    block = re.search(r"^test = \[(.*?)^\]", text, re.S | re.M).group(1)
    print("\n".join(re.findall(r'"([^"]+)"', block)))
EOF
  )
  "$py" -m pip install --quiet --disable-pip-version-check "${reqs[@]}"
fi

step "pip install . (maturin builds crates/py in release mode)"
t0=$(date +%s)
# a local project is always rebuilt and reinstalled (cargo's target/ keeps it incremental)
"$py" -m pip install --quiet --disable-pip-version-check .
echo "pip install . took $(( $(date +%s) - t0 ))s"

step "import ratefuse (from outside the repository)"
(cd / && "$py" -c 'import ratefuse, ratefuse.plotting; print("ratefuse", ratefuse.__version__, "from", ratefuse.__file__)')

step "ruff"
"$py" -m ruff check python
"$py" -m ruff format --check python

step "mypy --strict (python/ratefuse)"
"$py" -m mypy python/ratefuse

step "stubtest (python/ratefuse/_native.pyi against the built module)"
(cd / && "$py" -m mypy.stubtest ratefuse._native)

step "pytest"
# two workers (pytest-xdist): the suite is 155 s on one core of the 2-core CI machine, 116 s
# on two; the slowest tests are printed
"$py" -m pytest -n 2 --durations=12
