#!/usr/bin/env bash
# Typing checks of the Python package (after scripts/setup-python.sh has built it):
# 1. stubtest: the stub crates/rollcage-py/python/rollcage/_rollcage.pyi against the
#    built native module (names, signatures, defaults, final classes); it needs no
#    allowlist (should one become unavoidable, pass --allowlist FILE with a reason per
#    entry);
# 2. mypy --strict (crates/rollcage-py/mypy.ini) over the package and examples/python.
# stubtest re-analyses numpy's stubs on every run (no cache): about 20 s of CPU.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
"$PY" -m mypy.stubtest rollcage._rollcage --mypy-config-file crates/rollcage-py/mypy.ini
"$PY" -m mypy --config-file crates/rollcage-py/mypy.ini crates/rollcage-py/python/rollcage examples/python
