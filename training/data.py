"""Reading the dataset file written by `fingerwalk dataset` (safetensors +
JSON beside it) and sampling training windows."""

import json
import struct
from pathlib import Path

import numpy as np

DTYPES = {"F32": np.float32, "I32": np.int32}


def read_safetensors(path):
    """All tensors of a safetensors file as NumPy arrays (no extra package)."""
    raw = Path(path).read_bytes()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8 : 8 + n])
    base = 8 + n
    out = {}
    for name, info in header.items():
        if name == "__metadata__":
            continue
        a, b = info["data_offsets"]
        arr = np.frombuffer(raw, dtype=DTYPES[info["dtype"]], count=(b - a) // 4, offset=base + a)
        out[name] = arr.reshape(info["shape"]).copy()
    return out


class Dataset:
    """The per-frame arrays and the per-clip table of one dataset file."""

    def __init__(self, path):
        path = Path(path)
        st = path if path.suffix == ".safetensors" else path.with_name(path.name + ".safetensors")
        meta_path = st.with_suffix(".json")
        if not st.exists():
            raise SystemExit(f"{st}: dataset file not found (make it with `fingerwalk dataset`)")
        self.meta = json.loads(meta_path.read_text())
        if self.meta.get("format") != "fingerwalk-dataset":
            raise SystemExit(f"{meta_path}: not a fingerwalk dataset")
        self.t = read_safetensors(st)
        self.path = st
        self.clip_start = self.t["clip_start"]
        self.clip_style = self.t["clip_style"]
        self.clip_is_val = self.t["clip_is_val"].astype(bool)
        self.n_styles = len(self.meta["styles"]) + 1  # + "no style"
        self.state_dim = self.meta["state"]["dim"]
        self.n_joints = len(self.meta["state"]["joints"])

    def clips(self, val):
        """Indices of training (val=False) or validation clips."""
        return [i for i in range(len(self.clip_style)) if self.clip_is_val[i] == val]

    def windows(self, clips, length, batch, rng):
        """`batch` random windows of `length + 1` frames from `clips`
        (clips shorter than that are skipped). Returns a dict of arrays
        [B, length + 1, ...] plus the style ids [B]."""
        starts, styles = [], []
        usable = [c for c in clips if self.clip_start[c + 1] - self.clip_start[c] > length + 1]
        if not usable:
            raise SystemExit(f"no clip has more than {length + 1} frames")
        # Weight clips by length so every frame is equally likely.
        lens = np.array([self.clip_start[c + 1] - self.clip_start[c] - length - 1 for c in usable], dtype=np.float64)
        pick = rng.choice(len(usable), size=batch, p=lens / lens.sum())
        for k in pick:
            c = usable[k]
            s = self.clip_start[c] + rng.integers(0, self.clip_start[c + 1] - self.clip_start[c] - length - 1)
            # The target facing reads ahead; keep the window's lookahead inside the clip.
            starts.append((s, self.clip_start[c + 1] - 1))
            styles.append(self.clip_style[c])
        idx = np.array([[s + i for i in range(length + 1)] for s, _ in starts])
        ends = np.array([e for _, e in starts])
        out = {k: self.t[k][idx] for k in ("state", "root_delta", "contact", "foot_pad", "yaw")}
        out["style"] = np.array(styles, dtype=np.int64)
        out["idx"] = idx
        out["clip_end"] = ends
        return out
