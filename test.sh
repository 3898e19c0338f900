#!/usr/bin/env bash
# The project's test command: ./test.sh [extra cargo test args]
#
# 1. Installs the system tools the tests use, only where missing (C/C++
#    compiler for the header and example tests, valgrind, python3 with venv).
# 2. Creates .venv in the checkout with the pinned Python packages of
#    tests/python/requirements.txt (fmpy and its dependencies), and re-installs
#    them when that file changes.
# 3. Runs every Rust test of the workspace in release, with LAMBDA_ARM_VENV
#    pointing at the venv (tests that drive fmpy fail without it).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
root="$PWD"

log() { printf 'test.sh: %s\n' "$*" >&2; }

# --- system packages --------------------------------------------------------
missing=()
command -v cc >/dev/null 2>&1 || missing+=(gcc)
command -v c++ >/dev/null 2>&1 || missing+=(g++)
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
command -v python3 >/dev/null 2>&1 || missing+=(python3)
if command -v python3 >/dev/null 2>&1 && ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
    missing+=(python3-venv)
fi
if ((${#missing[@]})); then
    log "installing missing system packages: ${missing[*]}"
    if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null 2>&1; then
        log "cannot install ${missing[*]} (needs root and apt-get): install them and re-run"
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- Python venv --------------------------------------------------------------
venv="$root/.venv"
reqs="$root/tests/python/requirements.txt"
stamp="$venv/.lambda-arm-requirements"
if [[ ! -x "$venv/bin/python" ]]; then
    log "creating $venv"
    python3 -m venv "$venv"
fi
if [[ ! -x "$venv/bin/fmpy" ]] || ! cmp -s "$reqs" "$stamp"; then
    log "installing Python packages from tests/python/requirements.txt"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$reqs"
    cp "$reqs" "$stamp"
fi
export LAMBDA_ARM_VENV="$venv"

# --- tests --------------------------------------------------------------------
exec cargo test --workspace --release "$@"
