"""Per-frame cost of the two networks in onnxruntime, one thread, batch 1,
on the same ONNX files tract runs: the reference for tract's figure
(`cargo bench -p fingerwalk-core --bench synth`; tools/bench-synth.sh runs both).

    python -m training.bench_onnxruntime [--model models/] [--frames 3000]
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", default="models")
    p.add_argument("--frames", type=int, default=3000)
    a = p.parse_args()
    d = Path(a.model)
    meta = json.loads((d / "model.json").read_text())
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    mv = ort.InferenceSession(str(d / "movement.onnx"), so, providers=["CPUExecutionProvider"])
    ps = ort.InferenceSession(str(d / "pose.onnx"), so, providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    shp = lambda n: [int(x) for x in meta[n]["inputs"]["x"]]
    x_m = rng.normal(size=shp("movement")).astype(np.float32)
    h_m = np.zeros(meta["movement"]["inputs"]["h"], np.float32)
    x_g = rng.normal(size=meta["pose"]["inputs"]["x_gate"]).astype(np.float32)
    h_g = np.zeros(meta["pose"]["inputs"]["h"], np.float32)
    x_p = rng.normal(size=shp("pose")).astype(np.float32)
    for _ in range(200):  # warm-up
        _, h_m = mv.run(None, {"x": x_m, "h": h_m})
        _, h_g, _ = ps.run(None, {"x_gate": x_g, "h": h_g, "x": x_p})
    t0 = time.perf_counter()
    for _ in range(a.frames):
        _, h_m = mv.run(None, {"x": x_m, "h": h_m})
    t1 = time.perf_counter()
    for _ in range(a.frames):
        _, h_g, _ = ps.run(None, {"x_gate": x_g, "h": h_g, "x": x_p})
    t2 = time.perf_counter()
    m_us = (t1 - t0) / a.frames * 1e6
    p_us = (t2 - t1) / a.frames * 1e6
    print(f"onnxruntime {ort.__version__}, 1 thread: movement {m_us:.1f} us/frame, pose {p_us:.1f} us/frame, "
          f"both {m_us + p_us:.1f} us/frame")
    print(json.dumps({"onnxruntime_us_per_frame": {"movement": m_us, "pose": p_us, "both": m_us + p_us}}))


if __name__ == "__main__":
    main()
