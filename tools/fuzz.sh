#!/usr/bin/env bash
# Fuzzes the readers of untrusted files with cargo fuzz (libFuzzer), one
# target after another on one core:
#   bvh_read      fingerwalk_core::bvh::parse
#   session_load  Session::from_json_str (and save + reload of what loads)
#   gltf_read     fingerwalk_exporters::gltf_reader::read_slice (`diff`)
#   model_meta    ModelMeta::parse_checked (model.json checks of Model::load)
#   fbx_read      fingerwalk_exporters::character_fbx::from_bytes, then the
#                 character read from the glTF it converts to (rig, meshes)
#   gltf_character  a glTF / GLB read as a character (GltfFile::from_bytes,
#                 read_character_from, meshes_from)
#
# Usage: tools/fuzz.sh [SECONDS_PER_TARGET (600)] [TARGET...]
#
# Needs cargo-fuzz and a nightly toolchain. No sanitizer (the project's one
# unsafe module hands ufbx's tasks to threads; the C code is not
# instrumented): what is looked for is panics, integer overflows (debug
# assertions on), out-of-memory (2 GB) and hangs (10 s an input).
# Corpora are seeded from files fingerwalk makes (and from the mocap under
# /work/shared/data when it is there); corpora, crash artifacts and logs stay
# under fuzz/ and are not committed. A crash input worth keeping goes to
# tests/fuzz-regressions/TARGET/, which tests/tests/fuzz_regressions.rs
# replays. Logs: fuzz/logs/TARGET.log; final stats: fuzz/logs/summary.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(bvh_read session_load gltf_read model_meta fbx_read gltf_character)

logs=fuzz/logs
seeds=fuzz/seeds
mkdir -p "$logs" "$seeds"

# The fingerwalk binary that makes the seed files: $FINGERWALK, a release
# build already there, or one built now.
if [ -n "${FINGERWALK:-}" ]; then
    fw=("$FINGERWALK")
elif [ -x target/release/fingerwalk ]; then
    fw=(target/release/fingerwalk)
else
    fw=(cargo run -q --release -p fingerwalk --)
fi

# Keeps the hierarchy and the first N frames of a BVH (a small seed).
trim_bvh() { # IN OUT N
    awk -v n="$3" '
        /^[ \t]*Frames:/ { print "Frames: " n; next }
        /^[ \t]*Frame Time:/ { print; body = 1; next }
        body { if (k++ < n) print; next }
        { print }' "$1" >"$2"
}

seed() { # TARGET FILE...
    local dir=fuzz/corpus/$1
    shift
    mkdir -p "$dir"
    for f in "$@"; do
        [ -s "$f" ] && cp "$f" "$dir/seed-$(basename "$f")"
    done
    return 0
}

make_seeds() {
    local s=$seeds
    "${fw[@]}" generate -o "$s/gen_walk.fwalk.json" --seconds 2 --style normal --seed 7
    "${fw[@]}" generate -o "$s/gen_run.fwalk.json" --run --seconds 1.5 --turn 40 --style none --seed 8
    "${fw[@]}" synth "$s/gen_walk.fwalk.json" -o "$s/synth_full.bvh"
    trim_bvh "$s/synth_full.bvh" "$s/synth.bvh" 4
    "${fw[@]}" convert "$s/synth.bvh" -o "$s/synth_copy.bvh"
    "${fw[@]}" convert "$s/synth.bvh" -o "$s/synth.glb"
    "${fw[@]}" convert "$s/synth.bvh" -o "$s/synth.gltf"
    "${fw[@]}" session-from-bvh "$s/synth_full.bvh" -o "$s/from_bvh.fwalk.json"
    local mocap=(/work/shared/data/bandai-namco-locomotion/train/dataset-2_walk_active_024.bvh
        /work/shared/data/bandai-namco-locomotion/train/dataset-2_run_feminine_021.bvh)
    for m in "${mocap[@]}"; do
        [ -f "$m" ] && trim_bvh "$m" "$s/mocap_$(basename "$m")" 3
    done
    seed bvh_read "$s"/synth.bvh "$s"/synth_copy.bvh "$s"/mocap_*.bvh
    seed session_load "$s"/gen_*.fwalk.json "$s"/from_bvh.fwalk.json samples/run.fwalk.json
    seed gltf_read "$s"/synth.glb "$s"/synth.gltf tests/golden/synth/run.glb
    seed gltf_character "$s"/synth.glb /work/shared/data/characters/RobotExpressive.glb
    seed model_meta models/model.json
    # The author's FBX characters (binary FBX 7) and, with Blender, one it
    # writes from a character fingerwalk made.
    seed fbx_read /work/shared/data/characters/quaternius-superhero/fbx/*.fbx
    if command -v blender >/dev/null; then
        blender -b --factory-startup --python-exit-code 1 --python tools/blender/export_fbx.py \
            -- "$s/synth.glb" "$s/synth.fbx" default && seed fbx_read "$s/synth.fbx"
    fi
    for t in bvh_read session_load gltf_read model_meta fbx_read gltf_character; do
        seed "$t" tests/fuzz-regressions/"$t"/*
    done
}

max_len() {
    case $1 in
        gltf_read) echo 262144 ;;
        gltf_character) echo 1048576 ;;
        fbx_read) echo 1048576 ;;
        session_load) echo 131072 ;;
        *) echo 65536 ;;
    esac
}

echo "making seeds with ${fw[*]}"
make_seeds >"$logs/seeds.log" 2>&1 || {
    echo "seeding failed, see $logs/seeds.log" >&2
    exit 1
}
(cd fuzz && cargo +nightly fuzz build -s none -a) >"$logs/build.log" 2>&1 || {
    echo "fuzz build failed, see $logs/build.log" >&2
    exit 1
}
for t in "${targets[@]}"; do
    echo "fuzzing $t for ${seconds}s (log $logs/$t.log)"
    status=0
    (cd fuzz && cargo +nightly fuzz run "$t" -s none -a -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
        -max_len="$(max_len "$t")" -print_final_stats=1) >"$logs/$t.log" 2>&1 || status=$?
    {
        echo "== $t (exit $status, ${seconds}s)"
        grep -E '^#[0-9]+[[:space:]]+DONE|^Done [0-9]+ runs|^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$logs/$t.log" || true
        grep -E '^(SUMMARY|==[0-9]+== ERROR)|panicked at|^artifact_prefix|Test unit written' "$logs/$t.log" || true
    } >>"$logs/summary.txt"
done
echo "done; see $logs/summary.txt"
