#!/usr/bin/env bash
# Creates the Python environment of `make validate` (argument: its folder, default
# .venv-validate) from validation/requirements.txt; does nothing when it is up to date.
set -euo pipefail
venv="${1:-.venv-validate}"
req="validation/requirements.txt"
stamp="$venv/.requirements.txt"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
    exit 0
fi
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req"
cp "$req" "$stamp"
