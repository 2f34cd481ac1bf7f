#!/usr/bin/env bash
# Installs what `make miri` needs, idempotently: a nightly toolchain (minimal profile)
# with the miri and rust-src components, and Miri's sysroot.
set -euo pipefail
if ! rustup run nightly rustc --version >/dev/null 2>&1; then
  rustup toolchain install nightly --profile minimal
fi
installed=$(rustup component list --toolchain nightly --installed)
for c in miri rust-src; do
  if ! grep -q "^$c" <<<"$installed"; then
    rustup component add "$c" --toolchain nightly
  fi
done
cargo +nightly miri setup >/dev/null
