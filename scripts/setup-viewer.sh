#!/usr/bin/env bash
# Installs the viewer's npm packages (pinned in viewer/package-lock.json), idempotently:
# `npm ci` only when node_modules is missing or older than the lock file.
set -euo pipefail
cd "$(dirname "$0")/../viewer"
if ! command -v npm >/dev/null 2>&1; then
  echo "npm not found: install Node.js 20 or later" >&2
  exit 1
fi
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  npm ci --no-audit --no-fund
fi
