#!/usr/bin/env bash
# Reproduces the shipped model in one command:
#   bash tools/train-model.sh [RUN_DIR] [MINUTES] [MINUTES_2]
# 1. `fingerwalk dataset` of the locomotion takes and of the standing takes
#    ($FINGERWALK_DATA, default ../shared/data);
# 2. stage 1: training from scratch on one CPU thread (PyTorch, the venv of
#    tools/install-trainer.sh) for MINUTES (default 85) into RUN_DIR/stage1;
# 3. stage 2: a warm start from stage 1's ONNX files for MINUTES_2 (default
#    35, so that both stages take the 2 hours of issue #13; 0 skips it) at a
#    lower learning rate, without teacher forcing, with the arms weighted up
#    in the velocity losses and their amplitude matched (L_amp), and half
#    the locomotion windows starting from the standing pose, into
#    RUN_DIR/model.
#    Each stage keeps checkpoints: run the same command again to resume a
#    stopped run (a finished stage is skipped);
# 4. the ONNX files and metadata land in RUN_DIR/model; copy them into
#    models/ with `cp RUN_DIR/model/{movement.onnx,pose.onnx,model.json,check.json,train_log.csv,loss_curves.png} models/`.
# FINGERWALK_BIN: a fingerwalk binary to use instead of building one.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
run=${1:-$repo/target/train-run}
minutes=${2:-85}
minutes2=${3:-35}
data=${FINGERWALK_DATA:-$repo/../shared/data}
for d in bandai-namco-locomotion bandai-namco-standing; do
    [ -d "$data/$d/train" ] || { echo "train-model: $data/$d/train not found (set FINGERWALK_DATA)" >&2; exit 1; }
done
if [ -z "${FINGERWALK_BIN:-}" ]; then
    cargo build --release -p fingerwalk
    FINGERWALK_BIN="${CARGO_TARGET_DIR:-$repo/target}/release/fingerwalk"
fi
mkdir -p "$run"
if [ ! -f "$run/bandai.safetensors" ]; then
    "$FINGERWALK_BIN" dataset --bvh "$data/bandai-namco-locomotion/train" -o "$run/bandai"
fi
if [ ! -f "$run/standing.safetensors" ]; then
    "$FINGERWALK_BIN" dataset --bvh "$data/bandai-namco-standing/train" -o "$run/standing"
fi
venv="$(bash tools/install-trainer.sh </dev/null | tail -n 1)"
train() { # OUT, then extra arguments
    local out=$1
    shift
    local resume=()
    [ -f "$out/checkpoint.pt" ] && resume=(--resume)
    "$venv/bin/python" -m training.train --data "$run/bandai.safetensors" \
        --standing "$run/standing.safetensors" --standing-fraction 0.2 \
        --out "$out" --batch 64 --window 60 --threads 1 "${resume[@]}" "$@"
}
if [ "$minutes2" = 0 ]; then
    train "$run/model" --minutes "$minutes"
    exit 0
fi
[ -f "$run/stage1/movement.onnx" ] || train "$run/stage1" --minutes "$minutes"
train "$run/model" --minutes "$minutes2" --init-onnx "$run/stage1" --lr 3e-4 \
    --teacher-fraction 0 --arms-weight 3 --arms-amp-weight 4 \
    --standing-start-fraction 0.5 --standing-start-ramp 10
