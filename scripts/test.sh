#!/usr/bin/env bash
# Install aquachat with every extra the tests exercise into ./.venv, then run the whole suite.
# This is the README's test command (`bash scripts/test.sh`); .ci/run calls exactly it.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[dev]"
.venv/bin/python -m ruff check src tests benchmarks
.venv/bin/python -m pytest "$@"
