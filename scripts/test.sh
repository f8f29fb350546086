#!/usr/bin/env bash
# Sets up the project with its test extra (scripts/bootstrap.sh --test), checks the code (ruff on everything,
# mypy on knowledge/ and trees/; configuration in pyproject.toml) and runs the whole test suite, Drake integration tests and
# the wheel test included, in one pytest-xdist worker per core (`-n auto --dist loadgroup`: docs/testing.md).
# Extra arguments go to pytest after those, e.g. `bash scripts/test.sh -m "not drake"` for the fast tests only,
# `bash scripts/test.sh -n 0` for the tests in one process.
# A worker that dies of a signal (an intermittent native crash in Mesa's GLX context creation under
# RenderEngineGl, docs/testing.md) fails its test; the tests of the files that failed then run once more, and the
# suite passes only if they all do (a genuine failure fails again).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh --test
echo "[test] ruff check"
.venv/bin/ruff check --quiet
echo "[test] mypy knowledge trees"
.venv/bin/mypy
export DRAKE_ALLOW_NETWORK=none
log=$(mktemp)
trap 'rm -f "$log"' EXIT
set +e
.venv/bin/python -m pytest -n auto --dist loadgroup "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
if [ "$status" -ne 0 ] && grep -q "crashed while running" "$log"; then
  # the files, not --last-failed: pytest's cache does not match a crashed test's loadgroup id, and then reruns all
  mapfile -t failed < <(grep -oE '^FAILED [^ :]+\.py' "$log" | cut -d' ' -f2 | sort -u)
  echo "[test] a worker died of a signal: the files that failed run once more (${#failed[@]}): ${failed[*]}"
  .venv/bin/python -m pytest -n auto --dist loadgroup "$@" "${failed[@]}"
  status=$?
fi
exit "$status"
