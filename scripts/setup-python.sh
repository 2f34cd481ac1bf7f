#!/usr/bin/env bash
# Sets up the Python side, idempotently: creates .venv with `python3 -m venv`, installs
# the pinned tools and libraries of crates/rollcage-py/python/requirements-dev.txt
# (skipped when the venv already has exactly that file installed), then builds the
# `rollcage` package in release mode and installs it into the venv (maturin develop:
# cargo rebuilds only what changed). Override the interpreter with PYTHON=...
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=.venv
REQ=crates/rollcage-py/python/requirements-dev.txt
PY=${PYTHON:-python3}

if ! command -v "$PY" >/dev/null 2>&1; then
  echo "setup-python: $PY not found (Python >= 3.11 is needed)" >&2
  exit 1
fi
if ! "$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
  echo "setup-python: $PY is $("$PY" -V 2>&1); the pinned numpy needs Python >= 3.11" >&2
  exit 1
fi
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
stamp="$VENV/.rollcage-requirements"
if ! cmp -s "$REQ" "$stamp"; then
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$REQ"
  cp "$REQ" "$stamp"
fi
cd crates/rollcage-py
VIRTUAL_ENV="$PWD/../../$VENV" "../../$VENV/bin/maturin" develop --release --quiet
