#!/usr/bin/env bash
# Sets up what a command needs on a fresh machine, idempotently. `bash scripts/bootstrap.sh` (what a mission
# needs: scripts/sandwich_mission.sh) or `bash scripts/bootstrap.sh --test` (that and the test stack:
# scripts/test.sh). Then a virtual environment in .venv with the project installed into it (editable) from the
# tested dependency set, constraints.txt (scripts/freeze_constraints.sh makes it): the mission needs the project
# alone; --test adds the test extra (pytest, Playwright, Ray for the cluster tests, ruff and mypy).
# Debian packages are installed where we are root; elsewhere each missing one is named on one line with what
# its absence costs, and the commands still work without it. Playwright drives the Debian Chromium (its own
# browser download is never used).
set -euo pipefail
cd "$(dirname "$0")/.."

mode=mission
case "${1:-}" in
    "") ;;
    --test) mode=test ;;
    *) echo "usage: bash scripts/bootstrap.sh [--test]" >&2; exit 2 ;;
esac

# ldconfig lives in /sbin, which a user's PATH often lacks
has_library() { "$(command -v ldconfig || echo /sbin/ldconfig)" -p 2>/dev/null | grep -q "$1"; }

# Debian packages: name|present when|what its absence costs|the commands that need it ("mission" or "test")
packages=(
    "graphviz|command -v dot|no tree pictures (the mission trees as .dot and .txt only)|mission"
    "libegl1|has_library libEGL.so.1|no camera rendering (Drake's renderers need EGL)|mission"
    "libopengl0|has_library libOpenGL.so.0|no camera rendering (Drake's renderers need OpenGL)|mission"
    "libglx-mesa0|has_library libGLX_mesa.so.0|slower rendering (VTK instead of the GL renderer)|mission"
    "libgl1-mesa-dri|test -d /usr/lib/x86_64-linux-gnu/dri -o -d /usr/lib/dri|slower rendering (VTK instead of the GL renderer)|mission"
    "xvfb|command -v Xvfb|slower rendering (the GL renderer needs an X display; VTK on EGL instead)|mission"
    "chromium|test -x /usr/bin/chromium|the browser tests are skipped|test"
    "default-jre-headless|command -v java|no HermiT check (map --check and its tests need Java)|test"
)

missing=() costs=()
for entry in "${packages[@]}"; do
    IFS="|" read -r name present cost needed_by <<<"$entry"
    [ "$needed_by" = mission ] || [ "$mode" = test ] || continue
    eval "$present" >/dev/null 2>&1 || { missing+=("$name"); costs+=("$cost"); }
done

if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
        echo "[bootstrap] installing Debian packages: ${missing[*]}"
        apt-get update -qq >/dev/null || echo "[bootstrap] apt-get update failed; trying anyway"
        for i in "${!missing[@]}"; do  # one at a time: a package that cannot be had spares the others
            DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[$i]}" >/dev/null \
                || echo "[bootstrap] could not install ${missing[$i]}: ${costs[$i]}"
        done
    else
        why=$([ "$(id -u)" = "0" ] && echo "no apt-get" || echo "not root")
        for i in "${!missing[@]}"; do
            echo "[bootstrap] missing Debian package ${missing[$i]} ($why, not installed): ${costs[$i]}"
        done
    fi
fi

if [ ! -x .venv/bin/python ]; then
    echo "[bootstrap] creating .venv"
    python3 -m venv .venv
fi
target=$([ "$mode" = test ] && echo ".[test]" || echo ".")
digest=$(cat pyproject.toml constraints.txt | sha1sum | cut -c1-12)
# A test set-up holds everything a mission needs, so its stamp serves both.
if [ ! -f ".venv/.installed-test-$digest" ] && [ ! -f ".venv/.installed-$mode-$digest" ]; then
    echo "[bootstrap] installing the project ($mode set, constraints.txt) into .venv (the first run takes a few minutes)"
    log=$(mktemp)
    if ! { .venv/bin/python -m pip install -q --upgrade pip \
           && .venv/bin/python -m pip install -q -c constraints.txt -e "$target"; } >"$log" 2>&1; then
        grep -v "^WARNING: Location" "$log" >&2
        echo "[bootstrap] pip install failed (full log: $log)" >&2
        exit 1
    fi
    rm -f "$log" .venv/.installed-*
    touch ".venv/.installed-$mode-$digest"
fi
