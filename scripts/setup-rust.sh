#!/usr/bin/env bash
# Installs what the Rust build needs, idempotently: the toolchain components that
# `make test` runs (rustfmt, clippy). Safe to run on every build.
set -euo pipefail
if ! command -v cargo >/dev/null 2>&1; then
  echo "cargo not found: install Rust from https://rustup.rs" >&2
  exit 1
fi
if command -v rustup >/dev/null 2>&1; then
  installed=$(rustup component list --installed 2>/dev/null || true)
  for c in rustfmt clippy; do
    if ! grep -q "^$c" <<<"$installed"; then
      rustup component add "$c"
    fi
  done
fi
