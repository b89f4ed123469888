#!/usr/bin/env bash
# The project's whole check: lint, format, types, tests. Used by the README and .ci/run.
set -euo pipefail
cd "$(dirname "$0")/.."
ruff check .
ruff format --check .
mypy
python -m pytest -q "$@"
