"""Writes the networks' inputs as the trainer assembles them, for every
step of one clip of a dataset, teacher forced (the clip's own state, root
motion and facing at every step), as JSON:

    python -m training.dump_inputs --data DATA.safetensors --clip 0 --out inputs.json

The step that makes frame t+1 gets the previous root motion rd[t-1] (rd[0]
at t = 0, as a rollout starts) and, for the pose network, rd[t]. The Rust
test `tests/tests/inputs_python.rs` assembles the same steps with the
synthesis stream's code and compares the numbers.
"""

import argparse
import json

import numpy as np
import torch

from .data import Dataset
from .model import LOOKAHEAD
from .train import Trainer, parse_args


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True)
    p.add_argument("--clip", type=int, default=0)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    ds = Dataset(a.data)
    # A small trainer: only its input assembly is used.
    tr = Trainer(parse_args(["--data", a.data, "--out", "unused", "--hidden", "8", "--experts", "2"]), ds)
    start, end = int(ds.clip_start[a.clip]), int(ds.clip_start[a.clip + 1])
    t = ds.t
    idx = np.arange(start, end)
    last = end - 1
    style = tr.style_onehot([int(ds.clip_style[a.clip])])
    steps = []
    with torch.no_grad():
        for k in range(len(idx) - 1):
            i = idx[k]
            f = lambda name, j: torch.as_tensor(t[name][j][None])
            contact = f("contact", i + 1)
            pad = f("foot_pad", i + 1).reshape(1, 4)
            yaw_ahead = torch.as_tensor(t["yaw"][min(i + LOOKAHEAD, last)][None])
            yaw_p = torch.as_tensor(t["yaw"][i][None])
            rd_prev = f("root_delta", max(i - 1, start))
            c_in, target, x_m = tr.movement_input(contact, pad, yaw_ahead, yaw_p, rd_prev, style)
            x_g, x_p = tr.pose_inputs(c_in, target, f("state", i), style, f("root_delta", i))
            steps.append({"x_move": x_m[0].tolist(), "x_gate": x_g[0].tolist(), "x_pose": x_p[0].tolist()})
    out = {
        "clip": a.clip,
        "frames": int(end - start),
        "styles": ds.meta["styles"],
        "style": int(ds.clip_style[a.clip]),
        "lookahead": LOOKAHEAD,
        "steps": steps,
    }
    with open(a.out, "w") as fh:
        json.dump(out, fh)


if __name__ == "__main__":
    main()
