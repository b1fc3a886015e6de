#!/usr/bin/env bash
# Install aquachat with every extra the tests exercise into ./.venv, then run the whole suite.
# This is the README's test command (`bash scripts/test.sh`); .ci/run calls exactly it.
#
# The `local` extra needs llama-cpp-python, which PyPI ships as source only (6-25 min to compile).
# It is built once, without host CPU flags (a native build crashes on some hosts here), into a wheel
# cache ($AQUACHAT_WHEEL_CACHE, default ~/.cache/aquachat/wheels) and installed from there.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
LLAMA_CPP_VERSION="0.3.36"
WHEEL_CACHE="${AQUACHAT_WHEEL_CACHE:-$HOME/.cache/aquachat/wheels}"
# The web console's browser tests drive Debian's chromium through Playwright (`playwright install`
# cannot download a browser here). Installed with apt-get when missing.
if ! command -v chromium >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -q chromium >/dev/null 2>&1 \
    || { $SUDO apt-get update -q && $SUDO apt-get install -y -q chromium; }
fi
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip

llama_wheel() {
  ls "$WHEEL_CACHE"/llama_cpp_python-"$LLAMA_CPP_VERSION"-*.whl 2>/dev/null | head -n 1 || true
}
mkdir -p "$WHEEL_CACHE"
if [ -z "$(llama_wheel)" ]; then
  echo "building llama-cpp-python $LLAMA_CPP_VERSION into $WHEEL_CACHE (once; several minutes)"
  CMAKE_ARGS="-DGGML_NATIVE=OFF -DGGML_AVX2=ON -DGGML_FMA=ON -DGGML_F16C=ON" \
    .venv/bin/python -m pip wheel --quiet --no-deps -w "$WHEEL_CACHE" \
    "llama-cpp-python[server]==$LLAMA_CPP_VERSION"
fi
.venv/bin/python -m pip install --quiet "$(llama_wheel)[server]"
# --only-binary: never fall back to compiling llama-cpp-python natively
.venv/bin/python -m pip install --quiet --only-binary llama-cpp-python -e ".[dev,local]"
.venv/bin/python -m ruff check src tests benchmarks
.venv/bin/python -m pytest "$@"
