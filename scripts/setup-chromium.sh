#!/usr/bin/env bash
# Installs Debian's Chromium for the browser test, idempotently: nothing to do when
# /usr/bin/chromium exists. (A test tool's own browser download cannot work here; the
# test drives this system browser through playwright-core.)
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
# fonts-liberation: readable HUD text in screenshots on a machine with no fonts.
$SUDO apt-get install -y --no-install-recommends chromium fonts-liberation
