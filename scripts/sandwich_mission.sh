#!/usr/bin/env bash
# Sets up the project (scripts/bootstrap.sh) and runs the main job: the sandwich mission on the
# project's default building, in the Drake simulation. Results go to runs/sandwich (or the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
export DRAKE_ALLOW_NETWORK=none
out="${1:-runs/sandwich}"
shift || true
exec .venv/bin/python -m executive run scenarios/sandwich_mission.yaml --out "$out" "$@"
