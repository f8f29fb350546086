#!/usr/bin/env bash
# Sets up the project with its test extra (scripts/bootstrap.sh --test), checks the code (ruff on everything,
# mypy on knowledge/ and trees/; configuration in pyproject.toml) and runs the whole test suite, Drake integration tests and
# the wheel test included, in one pytest-xdist worker per core (`-n auto --dist loadgroup`: docs/testing.md).
# Extra arguments go to pytest after those, e.g. `bash scripts/test.sh -m "not drake"` for the fast tests only,
# `bash scripts/test.sh -n 0` for the tests in one process.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh --test
echo "[test] ruff check"
.venv/bin/ruff check --quiet
echo "[test] mypy knowledge trees"
.venv/bin/mypy
export DRAKE_ALLOW_NETWORK=none
exec .venv/bin/python -m pytest -n auto --dist loadgroup "$@"
