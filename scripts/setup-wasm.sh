#!/usr/bin/env bash
# Adds the wasm32-unknown-unknown target for the browser build, idempotently.
set -euo pipefail
if command -v rustup >/dev/null 2>&1; then
  if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
    rustup target add wasm32-unknown-unknown
  fi
elif ! rustc --print target-list >/dev/null 2>&1; then
  echo "rustup not found: install the wasm32-unknown-unknown target by hand" >&2
  exit 1
fi
