#!/usr/bin/env bash
# Sets up the project (scripts/bootstrap.sh) and runs the whole test suite, Drake integration tests included.
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -m "not drake"` for the fast tests only.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
export DRAKE_ALLOW_NETWORK=none
exec .venv/bin/python -m pytest "$@"
