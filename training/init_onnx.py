"""Warm start: the networks' weights read back from a model folder's ONNX
files (`models/`), so that a run continues from the shipped model when its
checkpoint is gone (the checkpoint is not committed: it holds the optimiser
state too and is several times the size of the model).

torch.onnx keeps the names of the parameters it uses directly (`m.out.0.weight`,
`p.l1.w`); a GRU becomes one ONNX GRU node per layer whose W, R and B are
unnamed initializers, in the node's input order, with the gates stacked as
(z, r, h) where PyTorch stacks (r, z, n). `load` undoes that and checks the
result against onnxruntime on random inputs.
"""

from pathlib import Path

import numpy as np
import onnx
import torch
from onnx import numpy_helper


def _gru_to_torch(w):
    """[3H, X] in ONNX gate order (z, r, h) -> PyTorch order (r, z, n)."""
    h = w.shape[0] // 3
    return np.concatenate([w[h : 2 * h], w[:h], w[2 * h :]], axis=0)


def _params(path, prefix):
    """State-dict entries (without `prefix`) of the ONNX file at `path`."""
    g = onnx.load(str(path)).graph
    inits = {i.name: numpy_helper.to_array(i) for i in g.initializer}
    out = {k[len(prefix) :]: v for k, v in inits.items() if k.startswith(prefix)}
    grus = [n for n in g.node if n.op_type == "GRU"]
    for layer, node in enumerate(grus):
        w, r, b = (inits[name] for name in node.input[1:4])
        hidden = r.shape[2]
        out[f"@gru{layer}"] = {
            "weight_ih": _gru_to_torch(w[0]),
            "weight_hh": _gru_to_torch(r[0]),
            "bias_ih": _gru_to_torch(b[0, : 3 * hidden]),
            "bias_hh": _gru_to_torch(b[0, 3 * hidden :]),
        }
    return out


def _load_module(module, params, gru_name, keep_normalisers):
    sd = module.state_dict()
    new = {}
    for k, v in params.items():
        if k.startswith("@gru"):
            layer = int(k[4:])
            for part, arr in v.items():
                new[f"{gru_name}.{part}_l{layer}"] = arr
        else:
            new[k] = v
    missing = [k for k in sd if k not in new]
    if missing:
        raise SystemExit(f"init-onnx: the ONNX file has no weights for {missing}")
    for k, v in new.items():
        if k not in sd:
            raise SystemExit(f"init-onnx: unexpected weight {k} in the ONNX file")
        if tuple(sd[k].shape) != tuple(v.shape):
            raise SystemExit(f"init-onnx: {k} is {tuple(v.shape)} in the ONNX file, "
                             f"{tuple(sd[k].shape)} in this network (different sizes?)")
        # Normalisers are buffers computed from the data: the same data
        # gives the same values, other data would make the weights meaningless
        # (unless asked to keep the file's: the same takes, features changed).
        if k.endswith(".mean") or k.endswith(".std"):
            if not np.allclose(sd[k].numpy(), v, rtol=1e-4, atol=1e-5):
                if not keep_normalisers:
                    raise SystemExit(f"init-onnx: normaliser {k} differs from the data's: the model was "
                                     "trained on other data (--init-onnx-normalisers keeps the file's)")
                worst = float(np.max(np.abs(sd[k].numpy() - v) / np.maximum(np.abs(v), 1e-6)))
                print(f"init-onnx: kept the file's normaliser {k} (the data's differs by up to {worst:.1%})")
    module.load_state_dict({k: torch.as_tensor(np.array(v)) for k, v in new.items()})


def load(tr, folder, keep_normalisers=False):
    """Loads `folder`/movement.onnx and pose.onnx into the trainer's networks
    and checks them against onnxruntime (max abs difference < 1e-4). With
    `keep_normalisers`, input normalisers that differ from the data's are
    the file's."""
    import onnxruntime as ort

    folder = Path(folder)
    for name in ("movement.onnx", "pose.onnx"):
        if not (folder / name).is_file():
            raise SystemExit(f"init-onnx: {folder / name} not found (give a model folder such as models/)")
    _load_module(tr.move, _params(folder / "movement.onnx", "m."), "gru", keep_normalisers)
    _load_module(tr.pose, _params(folder / "pose.onnx", "p."), "gate", keep_normalisers)
    rng = np.random.default_rng(3)
    B = 1  # the ONNX files take one frame of one take
    f32 = lambda *s: rng.normal(0, 0.5, size=s).astype(np.float32)
    x_m, h_m = f32(B, tr.move.input_dim), f32(2, B, tr.move.hidden)
    x_g, h_g, x_p = f32(B, tr.pose.gate_input_dim), f32(1, B, tr.pose.gate_hidden), f32(B, tr.pose.input_dim)
    with torch.no_grad():
        want = [*tr.move(torch.as_tensor(x_m), torch.as_tensor(h_m)),
                *tr.pose(torch.as_tensor(x_g), torch.as_tensor(h_g), torch.as_tensor(x_p))[:2]]
    got = []
    for name, feeds in (("movement", (x_m, h_m)), ("pose", (x_g, h_g, x_p))):
        s = ort.InferenceSession(str(folder / f"{name}.onnx"), providers=["CPUExecutionProvider"])
        names = [i.name for i in s.get_inputs()]
        got += s.run(None, dict(zip(names, feeds)))[:2]
    diff = max(float(np.abs(w.numpy() - g).max()) for w, g in zip(want, got))
    if diff > 1e-4:
        raise SystemExit(f"init-onnx: the loaded networks differ from {folder}'s ONNX by {diff:.2e}")
    print(f"init-onnx: weights of {folder} loaded (max abs difference to onnxruntime {diff:.1e})")
