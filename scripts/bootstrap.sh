#!/usr/bin/env bash
# Sets up everything the project needs on a fresh machine, idempotently:
# Debian packages (graphviz for tree pictures, EGL/Mesa for headless rendering) where we are root,
# a virtual environment in .venv, and the project installed into it with its test extra.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    missing=()
    command -v dot >/dev/null 2>&1 || missing+=(graphviz)
    ldconfig -p | grep -q libEGL.so.1 || missing+=(libegl1)
    ldconfig -p | grep -q libOpenGL.so.0 || missing+=(libopengl0)
    ldconfig -p | grep -q libGLX_mesa.so.0 || missing+=(libglx-mesa0 libgl1-mesa-dri)
    if [ ${#missing[@]} -gt 0 ]; then
        echo "[bootstrap] installing Debian packages: ${missing[*]}"
        apt-get update -qq >/dev/null || echo "[bootstrap] apt-get update failed; trying the install anyway"
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null \
            || echo "[bootstrap] could not install ${missing[*]}; tree pictures or rendering may be unavailable"
    fi
fi

if [ ! -x .venv/bin/python ]; then
    echo "[bootstrap] creating .venv"
    python3 -m venv .venv
fi
stamp=.venv/.installed-$(sha1sum pyproject.toml | cut -c1-12)
if [ ! -f "$stamp" ]; then
    echo "[bootstrap] installing the project and its dependencies into .venv (first run takes a few minutes)"
    log=$(mktemp)
    if ! { .venv/bin/python -m pip install -q --upgrade pip && .venv/bin/python -m pip install -q -e ".[test]"; } >"$log" 2>&1; then
        grep -v "^WARNING: Location" "$log" >&2
        echo "[bootstrap] pip install failed (full log: $log)" >&2
        exit 1
    fi
    rm -f "$log"
    rm -f .venv/.installed-*
    touch "$stamp"
fi
