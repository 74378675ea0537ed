#!/usr/bin/env bash
# tract against onnxruntime on the same ONNX files, one thread each, in one
# run: prints both per-frame figures and the ratio tract / onnxruntime.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${FINGERWALK_VENV:-.venv}
[ -x "$venv/bin/python" ] || { echo "no Python venv at $venv (run tools/install-trainer.sh)" >&2; exit 1; }
tract=$(cargo bench -q -p fingerwalk-core --bench synth 2>/dev/null | tee /dev/stderr | grep '^{"tract' )
ort=$("$venv/bin/python" -m training.bench_onnxruntime --model models | tee /dev/stderr | grep '^{"onnx')
python3 - "$tract" "$ort" <<'PY'
import json, sys
t = json.loads(sys.argv[1])["tract_us_per_frame"]["both"]
o = json.loads(sys.argv[2])["onnxruntime_us_per_frame"]["both"]
print(f"tract {t:.1f} us/frame, onnxruntime {o:.1f} us/frame: tract / onnxruntime = {t / o:.2f}")
PY
