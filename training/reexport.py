"""Re-export ONNX + metadata from a training checkpoint (no training):

    python -m training.reexport --data DATA [--standing STANDING] --out models/ [--checkpoint OUT/checkpoint.pt]

Pass the run's standing data (`--standing`) when it had one: the initial
(standing) pose in model.json is picked from it.
"""

import argparse
import json
from pathlib import Path

import torch

from . import export as export_mod
from .data import Dataset
from .train import Trainer, parse_args


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--data", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--standing", help="the run's standing dataset file, if it had one")
    p.add_argument("--checkpoint")
    p.add_argument("--settings", help="model.json of the run, to keep its recorded settings")
    a = p.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ckpt = Path(a.checkpoint) if a.checkpoint else out / "checkpoint.pt"
    d = torch.load(ckpt, weights_only=False)
    settings = {}
    if a.settings:
        settings = json.loads(Path(a.settings).read_text())["training"]["settings"]
    targs = parse_args(["--data", a.data, "--out", str(out)] + [
        f"--{k.replace('_', '-')}={v}" for k, v in settings.items()
        if k in ("hidden", "experts") ])
    ds = Dataset(a.data, a.standing)
    tr = Trainer(targs, ds)
    tr.load(d)
    settings = settings or {k: v for k, v in vars(targs).items()}
    export_mod.export(tr, ds, out, settings)


if __name__ == "__main__":
    main()
