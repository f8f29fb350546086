#!/usr/bin/env bash
# Sets up what a mission needs (scripts/bootstrap.sh) and runs the main job: the sandwich mission on the
# project's default building, in the Drake simulation. Results go to runs/sandwich (or the first argument);
# further arguments go to `objsearch run`, e.g. `bash scripts/sandwich_mission.sh runs/s --meshcat`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
out="${1:-runs/sandwich}"
shift || true
# Model downloads stay off; --meshcat needs only Meshcat's local web server.
case " $* " in
    *" --meshcat "*) export DRAKE_ALLOW_NETWORK=meshcat ;;
    *) export DRAKE_ALLOW_NETWORK=none ;;
esac
exec .venv/bin/objsearch run scenarios/sandwich_mission.yaml --out "$out" "$@"
