#!/usr/bin/env bash
# Prints the path of a Python interpreter with the official evaluator (sn-trackeval 0.4.0)
# installed, creating the virtual environment on first use. Versions are pinned to the ones the
# cross-check was validated with. GSR_OFFICIAL_VENV overrides the location (default: the
# official-venv folder of the cargo target directory).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
venv=${GSR_OFFICIAL_VENV:-${CARGO_TARGET_DIR:-$root/target}/official-venv}
want="sn-trackeval==0.4.0 numpy==2.4.6 scipy==1.17.1"
stamp="$venv/.gsr-requirements"
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  python3 -m venv "$venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check $want >&2
  echo "$want" > "$stamp"
fi
echo "$venv/bin/python"
