#!/usr/bin/env bash
# Regenerates the sample sessions in samples/ with the procedural generator
# (deterministic: the same files every time).
set -euo pipefail
cd "$(dirname "$0")/.."
fw=(cargo run -q -p fingerwalk --)
"${fw[@]}" generate -o samples/walk.fwalk.json --seconds 8 --style normal --seed 1
"${fw[@]}" generate -o samples/walk_turn.fwalk.json --seconds 10 --turn 30 --turn-from 2 --turn-to 5 --style normal --seed 2
"${fw[@]}" generate -o samples/run.fwalk.json --run --seconds 6 --style normal --seed 3
"${fw[@]}" generate -o samples/walk_elderly.fwalk.json --seconds 8 --style elderly --seed 4
