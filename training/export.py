"""Export both networks to ONNX (one frame per call, recurrent state as
explicit inputs and outputs) with the metadata synthesis needs, check ONNX
against PyTorch, and draw the loss curves."""

import csv
import json
import time
from pathlib import Path

import numpy as np
import torch

from .model import CONTACT_DIM, LOOKAHEAD, MAX_TURN, TARGET_DIM, param_count

OPSET = 17


class MoveExport(torch.nn.Module):
    def __init__(self, m):
        super().__init__()
        self.m = m

    def forward(self, x, h):
        return self.m(x, h)


class PoseExport(torch.nn.Module):
    def __init__(self, p):
        super().__init__()
        self.p = p

    def forward(self, x_gate, h, x):
        return self.p(x_gate, h, x)


def sample_inputs(tr, ds, n, seed=7):
    """Real validation frames (teacher-forced inputs) for the checks."""
    rng = np.random.default_rng(seed)
    clips = ds.clips(True) or ds.clips(False)
    w = ds.windows(clips, 4, n, rng)
    B = n
    style = torch.nn.functional.one_hot(torch.as_tensor(w["style"]), ds.n_styles).float()
    contact = torch.as_tensor(w["contact"][:, 1])
    pad = torch.as_tensor(w["foot_pad"][:, 1])
    c_in = tr.contact_input(contact, pad)
    rel = torch.as_tensor(w["yaw"][:, 2] - w["yaw"][:, 0]).clamp(-MAX_TURN, MAX_TURN)
    target = torch.stack([torch.sin(rel), torch.cos(rel)], 1)
    rd_prev = torch.as_tensor(w["root_delta"][:, 0])
    x_m = torch.cat([rd_prev, c_in, target, style], 1)
    h_m = torch.as_tensor(rng.normal(0, 0.3, size=(2, B, tr.move.hidden)).astype(np.float32))
    x_g = torch.cat([c_in, style], 1)
    h_g = torch.as_tensor(rng.normal(0, 0.3, size=(1, B, tr.pose.gate_hidden)).astype(np.float32))
    s = torch.as_tensor(w["state"][:, 1])
    rd = torch.as_tensor(w["root_delta"][:, 1])
    x_p = torch.cat([c_in, target, s, style, rd], 1)
    return x_m, h_m, x_g, h_g, x_p


def initial_frame(ds):
    """The frame synthesis starts from, and a note saying which it is.

    With standing data: the first frame of the standing training take whose
    hands hang lowest (the actors stand at rest before they gesture), a
    standing pose as a user's take starts. Without: the first frame of the
    plain walking training clip ("walk", style "normal") that starts most
    still (other styles start in their own, sometimes odd, poses)."""
    stand = ds.clips(False, True)
    names = ds.meta["state"]["joints"]
    if stand:
        J = len(names)
        hands = [names.index("Hand_L"), names.index("Hand_R")]
        starts = [int(ds.clip_start[c]) for c in stand]
        height = [sum(float(ds.t["state"][s, 6 * J + 3 * h + 1]) for h in hands) for s in starts]
        k = int(np.argmin(height))
        return starts[k], f"first frame of the standing take {ds.meta['clips'][stand[k]]['name']} (hands lowest)"
    clips = ds.clips(False)
    plain = [c for c in clips if ds.meta["clips"][c]["content"] == "walk" and ds.meta["clips"][c]["style"] == "normal"
             and ds.meta["clips"][c]["name"].startswith("dataset-2")]
    starts = [int(ds.clip_start[c]) for c in (plain or clips)]
    speed = [float(np.abs(ds.t["root_delta"][s, :2]).sum()) for s in starts]
    return starts[int(np.argmin(speed))], \
        "state of the first frame of the plain walking training clip that starts most still"


def export(tr, ds, out, settings):
    out = Path(out)
    move, pose = MoveExport(tr.move).eval(), PoseExport(tr.pose).eval()
    x_m, h_m, x_g, h_g, x_p = sample_inputs(tr, ds, 16)
    with torch.no_grad():
        torch.onnx.export(move, (x_m[:1], h_m[:, :1]), out / "movement.onnx", opset_version=OPSET, dynamo=False,
                          input_names=["x", "h"], output_names=["root_delta", "h_out"])
        torch.onnx.export(pose, (x_g[:1], h_g[:, :1], x_p[:1]), out / "pose.onnx", opset_version=OPSET,
                          dynamo=False, input_names=["x_gate", "h", "x"], output_names=["state", "h_out", "weights"])
    # ONNX against PyTorch on validation frames, one frame per call.
    import onnxruntime as ort
    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    sm = ort.InferenceSession(str(out / "movement.onnx"), so, providers=["CPUExecutionProvider"])
    sp = ort.InferenceSession(str(out / "pose.onnx"), so, providers=["CPUExecutionProvider"])
    worst = 0.0
    checks = []
    with torch.no_grad():
        for i in range(x_m.shape[0]):
            rd, hm = move(x_m[i : i + 1], h_m[:, i : i + 1])
            st, hg, wts = pose(x_g[i : i + 1], h_g[:, i : i + 1], x_p[i : i + 1])
            o_m = sm.run(None, {"x": x_m[i : i + 1].numpy(), "h": h_m[:, i : i + 1].numpy()})
            o_p = sp.run(None, {"x_gate": x_g[i : i + 1].numpy(), "h": h_g[:, i : i + 1].numpy(),
                                "x": x_p[i : i + 1].numpy()})
            for a, b in zip([rd, hm, st, hg, wts], o_m + o_p):
                worst = max(worst, float(np.abs(a.numpy() - b).max()))
            if i < 4:
                checks.append({
                    "movement": {"x": x_m[i].tolist(), "h": h_m[:, i].flatten().tolist(),
                                 "root_delta": rd[0].tolist(), "h_out": hm.flatten().tolist()},
                    "pose": {"x_gate": x_g[i].tolist(), "h": h_g[:, i].flatten().tolist(), "x": x_p[i].tolist(),
                             "state": st[0].tolist(), "h_out": hg.flatten().tolist(), "weights": wts[0].tolist()},
                })
    print(f"ONNX vs PyTorch on {x_m.shape[0]} validation frames: max abs difference {worst:.3g}")
    (out / "check.json").write_text(json.dumps({"max_abs_diff_onnxruntime": worst, "frames": checks}) + "\n")

    meta = ds.meta
    # The pose synthesis starts from: the first frame of the plain walking
    # training clip ("walk", style "normal") that starts most still, a
    # neutral standing pose from the data itself (other styles start in
    # their own, sometimes odd, poses).
    s0, s0_note = initial_frame(ds)
    metadata = {
        "format": "fingerwalk-model",
        # The inputs are computed as the dataset's were (a new layout in
        # `core::features` bumps the dataset's version, and synthesis checks it).
        "feature_version": int(meta["feature_version"]),
        "name": settings.get("name", "fingerwalk"),
        "fps": meta["fps"],
        "lookahead_frames": LOOKAHEAD,
        "max_turn_rad": MAX_TURN,
        "styles": meta["styles"],
        "initial_state": ds.t["state"][s0].tolist(),
        "initial_state_note": s0_note,
        "style_note": meta["style_note"],
        "state": meta["state"],
        "skeleton": meta["skeleton"],
        "feet": meta["feet"],
        "movement": {
            "file": "movement.onnx",
            "inputs": {"x": [1, tr.move.input_dim], "h": [2, 1, tr.move.hidden]},
            "outputs": {"root_delta": [1, 3], "h_out": [2, 1, tr.move.hidden]},
            "x_layout": [["root_delta_prev", 3], ["contact", CONTACT_DIM], ["target", TARGET_DIM],
                         ["style", ds.n_styles]],
            "parameters": param_count(tr.move),
        },
        "pose": {
            "file": "pose.onnx",
            "inputs": {"x_gate": [1, tr.pose.gate_input_dim], "h": [1, 1, tr.pose.gate_hidden],
                       "x": [1, tr.pose.input_dim]},
            "outputs": {"state": [1, tr.pose.state_dim], "h_out": [1, 1, tr.pose.gate_hidden],
                        "weights": [1, tr.pose.experts]},
            "x_gate_layout": [["contact", CONTACT_DIM], ["style", ds.n_styles]],
            "x_layout": [["contact", CONTACT_DIM], ["target", TARGET_DIM], ["state", tr.pose.state_dim],
                         ["style", ds.n_styles], ["root_delta", 3]],
            "experts": tr.pose.experts,
            "parameters": param_count(tr.pose),
        },
        # The networks' own (a warm start may keep its files', see init_onnx).
        "normalisation": {
            "root_delta_mean": tr.move.rd.mean.tolist(),
            "root_delta_std": tr.move.rd.std.tolist(),
            "foot_pad_mean": ds.t["foot_pad_mean"].tolist(),
            "foot_pad_std": tr.move.contact.std[2:].tolist(),
        },
        "normalisation_note": "baked into the ONNX graphs; recorded here for reference",
        "training": {
            "data": Path(ds.path).name,
            "clips_train": len(ds.clips(False)),
            "clips_val": len(ds.clips(True)),
            "standing_data": Path(ds.standing_path).name if ds.standing_path else None,
            "clips_standing_train": len(ds.clips(False, True)),
            "clips_standing_val": len(ds.clips(True, True)),
            "frames": meta["frames"],
            "steps": tr.step,
            "minutes": round(tr.elapsed / 60, 2),
            "settings": settings,
            "torch": torch.__version__,
            "onnx_opset": OPSET,
            "max_abs_diff_onnxruntime": worst,
        },
        "licence": "Trained on the Bandai Namco Research Motion Dataset (CC BY-NC 4.0): non-commercial use only.",
    }
    (out / "model.json").write_text(json.dumps(metadata, indent=1) + "\n")
    plot_losses(out / "train_log.csv", out / "loss_curves.png")


def plot_losses(log_path, png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no loss curve plot")
        return
    if not Path(log_path).exists():
        print(f"{log_path}: no training log, no loss curve plot")
        return
    rows = list(csv.DictReader(open(log_path)))
    if not rows:
        return
    titles = {"total": "total loss", "r": "L_r", "fk": "L_FK", "d": "L_d", "c": "L_c", "ct": "L_ct", "v": "L_v",
              "a": "L_a", "amp": "L_amp (arms' amplitude)"}
    # Older logs lack the later terms.
    keys = [k for k in titles if k in rows[0]]
    fig, axes = plt.subplots(3, 3, figsize=(14, 10))
    for ax in axes.flat[len(keys):]:
        ax.axis("off")
    for ax, k in zip(axes.flat, keys):
        for split, style in (("train", "-"), ("val", "o-")):
            xs = [float(r["minutes"]) for r in rows if r["split"] == split]
            ys = [float(r[k]) for r in rows if r["split"] == split]
            if split == "train" and len(ys) > 50:
                n = max(1, len(ys) // 200)
                ys = np.convolve(ys, np.ones(n * 5) / (n * 5), mode="same").tolist()
            if xs:
                ax.plot(xs, ys, style, label=split, markersize=3)
        ax.set_yscale("log")
        ax.set_title(titles[k])
        ax.set_xlabel("minutes")
        ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=80)
    plt.close(fig)
