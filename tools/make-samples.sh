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
# The sample walk, its cycle and its frames on the free test character, when it is there
# (out/ is not committed: the files hold the character's meshes).
robot="${FINGERWALK_DATA:-../shared/data}/characters/RobotExpressive.glb"
if [ -f "$robot" ]; then
    mkdir -p out
    on_robot=(--character "$robot" --skin 0 --map samples/robot_expressive.map.json)
    "${fw[@]}" synth samples/walk.fwalk.json "${on_robot[@]}" -o out/robot_walk.glb
    "${fw[@]}" cycle samples/walk.fwalk.json "${on_robot[@]}" -o out/robot_walk_loop.glb
    "${fw[@]}" render samples/walk.fwalk.json "${on_robot[@]}" -o out/robot_frames
else
    echo "make-samples: $robot not found; the RobotExpressive samples are skipped"
fi
