#!/usr/bin/env bash
# Creates (or reuses) the trainer's Python venv and installs
# training/requirements.txt into it. The venv lives outside the clone so
# that CI reuses it between runs: $FINGERWALK_VENV, default
# ~/.cache/fingerwalk/venv. Prints the venv path on the last line.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${FINGERWALK_VENV:-$HOME/.cache/fingerwalk/venv}
req=training/requirements.txt
stamp="$venv/.fingerwalk-requirements"
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
  echo "trainer venv up to date: $venv" >&2
else
  echo "installing the trainer's requirements into $venv (torch is large: a few minutes)" >&2
  mkdir -p "$(dirname "$venv")"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$req"
  cp "$req" "$stamp"
fi
echo "$venv"
