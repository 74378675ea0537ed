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


FRAME_ARRAYS = ("state", "root_delta", "contact", "foot_pad", "yaw")


def _open(path):
    path = Path(path)
    st = path if path.suffix == ".safetensors" else path.with_name(path.name + ".safetensors")
    meta_path = st.with_suffix(".json")
    if not st.exists():
        raise SystemExit(f"{st}: dataset file not found (make it with `fingerwalk dataset`)")
    meta = json.loads(meta_path.read_text())
    if meta.get("format") != "fingerwalk-dataset":
        raise SystemExit(f"{meta_path}: not a fingerwalk dataset")
    return st, meta, read_safetensors(st)


class Dataset:
    """The per-frame arrays and the per-clip table of one dataset file, plus
    optionally a second file of standing takes (`standing`): its clips are
    appended and flagged in `clip_is_standing`. The normalisation statistics
    stay those of the main (locomotion) file, so the standing data does not
    move the networks' input scales."""

    def __init__(self, path, standing=None):
        st, self.meta, self.t = _open(path)
        self.path = st
        n_main = len(self.t["clip_style"])
        self.standing_path = None
        if standing:
            sst, smeta, st_t = _open(standing)
            self.standing_path = sst
            if smeta["styles"] != self.meta["styles"]:
                raise SystemExit(f"{sst}: style vocabulary differs from {st} ({smeta['styles']} vs {self.meta['styles']})")
            if smeta["state"] != self.meta["state"] or smeta["feature_version"] != self.meta["feature_version"]:
                raise SystemExit(f"{sst}: state layout or feature version differs from {st}")
            offset = self.t["state"].shape[0]
            for k in FRAME_ARRAYS:
                self.t[k] = np.concatenate([self.t[k], st_t[k]])
            self.t["clip_start"] = np.concatenate([self.t["clip_start"][:-1], st_t["clip_start"] + offset])
            for k in ("clip_style", "clip_is_val"):
                self.t[k] = np.concatenate([self.t[k], st_t[k]])
            self.meta = dict(self.meta)
            self.meta["clips"] = list(self.meta["clips"]) + list(smeta["clips"])
            self.meta["frames"] = self.meta["frames"] + smeta["frames"]
        self.clip_is_standing = np.arange(len(self.t["clip_style"])) >= n_main
        self.clip_start = self.t["clip_start"]
        self.clip_style = self.t["clip_style"]
        self.clip_is_val = self.t["clip_is_val"].astype(bool)
        self.n_styles = len(self.meta["styles"]) + 1  # + "no style"
        self.state_dim = self.meta["state"]["dim"]
        self.n_joints = len(self.meta["state"]["joints"])

    def clips(self, val, standing=False):
        """Indices of training (val=False) or validation clips, of the
        locomotion file (standing=False) or the standing one."""
        return [i for i in range(len(self.clip_style))
                if self.clip_is_val[i] == val and self.clip_is_standing[i] == standing]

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
        out = {k: self.t[k][idx] for k in FRAME_ARRAYS}
        out["style"] = np.array(styles, dtype=np.int64)
        out["standing"] = np.array([self.clip_is_standing[usable[k]] for k in pick], dtype=np.float32)
        out["idx"] = idx
        out["clip_end"] = ends
        return out

    def mixed_windows(self, loco, stand, length, batch, rng, stand_fraction):
        """Windows of which about `stand_fraction` come from the standing
        clips `stand` and the rest from `loco` (the batch is concatenated)."""
        n_stand = int(rng.binomial(batch, stand_fraction)) if stand else 0
        parts = [self.windows(c, length, n, rng) for c, n in ((loco, batch - n_stand), (stand, n_stand)) if n > 0]
        if len(parts) == 1:
            return parts[0]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
