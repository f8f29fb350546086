#!/usr/bin/env bash
# Sets up everything the project needs on a fresh machine, idempotently:
# Debian packages (graphviz for tree pictures, EGL/Mesa and Xvfb for headless rendering, Chromium for the web page's
# browser tests, driven by Playwright with this browser: Playwright's own browser download is never used) where we are root,
# a virtual environment in .venv, and the project installed into it with its test extra (which includes the
# cluster extra, Ray, for campaigns on a Ray cluster).
set -euo pipefail
cd "$(dirname "$0")/.."

apt_install() {  # apt_install WHAT PACKAGE...: install where missing; a failure only warns (WHAT may be unavailable)
    local what=$1; shift
    echo "[bootstrap] installing Debian packages: $*"
    [ -n "${apt_updated:-}" ] || { apt-get update -qq >/dev/null || echo "[bootstrap] apt-get update failed; trying anyway"; }
    apt_updated=1
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null \
        || echo "[bootstrap] could not install $*; $what may be unavailable"
}

if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    missing=()
    command -v dot >/dev/null 2>&1 || missing+=(graphviz)
    ldconfig -p | grep -q libEGL.so.1 || missing+=(libegl1)
    ldconfig -p | grep -q libOpenGL.so.0 || missing+=(libopengl0)
    ldconfig -p | grep -q libGLX_mesa.so.0 || missing+=(libglx-mesa0 libgl1-mesa-dri)
    command -v Xvfb >/dev/null 2>&1 || missing+=(xvfb)  # the cameras' GL renderer (VTK without it, slower)
    [ ${#missing[@]} -eq 0 ] || apt_install "tree pictures or rendering" "${missing[@]}"
    [ -x /usr/bin/chromium ] || apt_install "the browser tests" chromium  # apart: a failure here spares the rest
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
