#!/usr/bin/env bash
# Builds the C ABI for the browser: target/wasm32-unknown-unknown/wasm-release/rollcage_ffi.wasm
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup-wasm.sh
cargo build -p rollcage-ffi --target wasm32-unknown-unknown --profile wasm-release
