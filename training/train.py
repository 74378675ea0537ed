"""Train the movement and pose networks on a `fingerwalk dataset` file.

    python -m training.train --data DATA --out models/ [--minutes 45]

Both networks train together on rollouts: each window of a few seconds is
run step by step with the networks' own predictions fed back (after a
teacher-forced warm-up that fades out over the first part of training), with
finger-like noise on the inputs. Loss (paper-notes.md):
    L = w1 L_r + w2 L_FK + w3 L_d + w4 L_c + w5 L_ct
Checkpoints and a CSV log are written to OUT as training goes, so a stopped
run loses little (`--resume` continues from the checkpoint).
"""

import argparse
import csv
import json
import math
import time
from pathlib import Path

import numpy as np
import torch

from . import export as export_mod
from .data import Dataset
from .model import (CONTACT_DIM, LOOKAHEAD, MAX_TURN, ForwardKinematics, MovementNet, PoseNet,
                    param_count)

DM = 10.0  # positions in the losses are in decimetres, so their scale matches L_r


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, help="dataset file from `fingerwalk dataset` (.safetensors)")
    p.add_argument("--out", required=True, help="output folder (models/)")
    p.add_argument("--minutes", type=float, default=45.0, help="training time budget")
    p.add_argument("--max-steps", type=int, default=0, help="stop after this many steps (0 = time only)")
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--window", type=int, default=60, help="frames per rollout window")
    p.add_argument("--warmup-frames", type=int, default=8, help="teacher-forced frames at the start of a window")
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--hidden", type=int, default=256)
    p.add_argument("--experts", type=int, default=8)
    p.add_argument("--no-contact-losses", action="store_true", help="ablation: w4 = w5 = 0")
    p.add_argument("--resume", action="store_true")
    p.add_argument("--init-onnx", metavar="DIR", help="start from the weights of a model folder's ONNX files "
                   "(models/): a warm start that continues a finished run whose checkpoint is gone")
    p.add_argument("--init-onnx-normalisers", action="store_true",
                   help="with --init-onnx: keep the ONNX files' input normalisers where the data's differ (a "
                   "warm start across a feature change: the weights were trained with those scales)")
    p.add_argument("--teacher-fraction", type=float, default=0.3,
                   help="share of the budget over which teacher forcing fades from 1 to 0 (0: none, for a "
                   "warm start from a model that already runs on its own predictions)")
    p.add_argument("--val-every", type=int, default=200)
    p.add_argument("--name", default="fingerwalk-default")
    p.add_argument("--standing", help="dataset file of standing takes (`fingerwalk dataset` of the standing "
                   "subset); its windows train the lower body and root only (the arms' losses are masked)")
    p.add_argument("--arms-weight", type=float, default=1.0,
                   help="weight of the forearms and hands in the velocity and acceleration losses")
    p.add_argument("--standing-fraction", type=float, default=0.2, help="share of standing windows in a batch")
    p.add_argument("--standing-start-fraction", type=float, default=0.0,
                   help="share of locomotion windows that start from the synthesis's standing pose (zero root "
                   "motion, no teacher-forced warm-up) as a user's take does, instead of from the mocap frame")
    p.add_argument("--standing-start-ramp", type=int, default=30,
                   help="frames over which a standing-start window's losses fade in (the networks need a few "
                   "frames to reach the mocap's walk from the standing pose)")
    p.add_argument("--arms-amp-weight", type=float, default=0.0,
                   help="weight of the arms' amplitude loss: each window's RMS acceleration of the forearms and "
                   "hands against the mocap's (the squared-error losses favour damped, floaty arms)")
    return p.parse_args(argv)


WEIGHTS = {"r": 1.0, "fk": 1.0, "d": 0.1, "c": 2.0, "ct": 2.0, "v": 0.1, "a": 0.3, "amp": 0.0}

# Joints whose losses count in standing windows: the standing takes' legs,
# hips and feet are a clean reference, their arms and upper body gesture
# (raise, wave, bow), which a standing character should not learn to do.
LOWER_BODY = ("Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R")
# Extra weight of the feet in the velocity and acceleration losses (the
# pops at lift-off and touch-down are the feet's).
FEET_WEIGHT = 3.0
# Extra weight of the arms in the velocity and acceleration losses: the
# first model's arms swung about 0.7x the mocap's (a floaty upper body).
# Off (1.0) unless asked (`--arms-weight`), so earlier runs stay as they were.
ARMS = ("LowerArm_L", "Hand_L", "LowerArm_R", "Hand_R")
WARM_START_RAMP_STEPS = 100  # steps over which a warm start's learning rate ramps up
CM = 100.0  # velocities and accelerations per frame are in centimetres


def wrap(a):
    return torch.atan2(torch.sin(a), torch.cos(a))


def from_pad(pad):
    """[..., 2] pad (x right, y forward) -> [..., 2] character (x left, z forward)."""
    return torch.stack([-pad[..., 0], pad[..., 1]], dim=-1)


def carry(p_xz, rd):
    """Points [B, 2] (x, z) of the frame t+1 into the frame t through the
    root motion rd [B, 3] = (dx, dz, dyaw): p_t = Ry(dyaw) p + d."""
    c, s = torch.cos(rd[:, 2]), torch.sin(rd[:, 2])
    x, z = p_xz[:, 0], p_xz[:, 1]
    # Ry(a) maps (x, z) to (x cos a + z sin a, -x sin a + z cos a).
    return torch.stack([x * c + z * s + rd[:, 0], -x * s + z * c + rd[:, 1]], dim=1)


def jitter_contacts(contact, rng):
    """Contact timing noise like a finger's: each foot's contacts grow or
    shrink by one frame, independently per window."""
    out = contact.copy()
    B, T, _ = contact.shape
    for b in range(B):
        for k in range(2):
            r = rng.random()
            c = contact[b, :, k]
            if r < 0.25:  # dilate
                out[b, 1:, k] = np.maximum(out[b, 1:, k], c[:-1])
            elif r < 0.5:  # erode
                out[b, 1:, k] = np.minimum(out[b, 1:, k], c[:-1])
    return out


class Trainer:
    def __init__(self, args, ds):
        self.args, self.ds = args, ds
        t = ds.t
        self.S = ds.n_styles
        self.D = ds.state_dim
        self.J = ds.n_joints
        self.move = MovementNet(self.S, t["root_delta_mean"], t["root_delta_std"], t["foot_pad_std"].tolist())
        self.pose = PoseNet(self.S, t["state_mean"], t["state_std"], t["foot_pad_std"].tolist(),
                            t["root_delta_mean"], t["root_delta_std"], experts=args.experts, hidden=args.hidden)
        self.fk = ForwardKinematics(t["parents"], t["offsets"])
        feet = ds.meta["feet"]
        self.ankles, self.toes = feet["ankles"], feet["toes"]
        names = ds.meta["state"]["joints"]
        def find(*cands):
            for c in cands:
                if c in names:
                    return names.index(c)
            raise SystemExit(f"no joint among {cands} in the dataset")
        self.facing_joints = (find("UpperLeg_L"), find("UpperLeg_R"), find("UpperArm_L"), find("UpperArm_R"))
        lower = torch.tensor([1.0 if n in LOWER_BODY else 0.0 for n in names])
        self.lower_joints = lower
        J = self.J
        self.lower_state = torch.cat([lower.repeat_interleave(6), lower.repeat_interleave(3), lower.repeat_interleave(3)])
        jw = torch.ones(J)
        for j in list(self.ankles) + list(self.toes):
            jw[j] = FEET_WEIGHT
        self.arm_joints = [names.index(n) for n in ARMS if n in names]
        jw[self.arm_joints] = args.arms_weight
        self.joint_weight = jw / jw.mean()
        # The pose a user's take starts from (export.initial_frame, which
        # model.json records as initial_state): standing-start windows
        # begin there.
        self.standing_state = torch.as_tensor(ds.t["state"][export_mod.initial_frame(ds)[0]])
        self.opt = torch.optim.AdamW(list(self.move.parameters()) + list(self.pose.parameters()), lr=args.lr,
                                     weight_decay=1e-4)
        self.step = 0
        self.elapsed = 0.0

    def style_onehot(self, style, drop_rng=None):
        s = torch.as_tensor(style)
        if drop_rng is not None:
            drop = torch.as_tensor(drop_rng.random(len(style)) < 0.2)
            s = torch.where(drop, torch.zeros_like(s), s)
        return torch.nn.functional.one_hot(s, self.S).float()

    def contact_input(self, contact, pad):
        """[B, 2] flags and [B, 4] pads -> [B, 6] with pads zeroed off-contact."""
        mask = contact.repeat_interleave(2, dim=1)
        return torch.cat([contact, pad * mask], dim=1)

    def movement_input(self, contact, pad, yaw_ahead, yaw_p, rd_prev, style):
        """The movement network's input for the step that makes frame t+1:
        the contacts and pads of t+1, the target facing (LOOKAHEAD frames
        ahead) relative to the current facing, clamped, as (sin, cos), the
        previous root motion and the style. Returns (c_in, target, x_m).
        The synthesis stream assembles the same (core/src/synth/inputs.rs;
        tests/tests/inputs_python.rs compares the numbers)."""
        c_in = self.contact_input(contact, pad)
        rel = wrap(yaw_ahead - yaw_p).clamp(-MAX_TURN, MAX_TURN)
        target = torch.stack([torch.sin(rel), torch.cos(rel)], dim=1)
        x_m = torch.cat([rd_prev, c_in, target, style], dim=1)
        return c_in, target, x_m

    def pose_inputs(self, c_in, target, s, style, rd):
        """The pose network's gate and main inputs, with the root motion rd
        the movement network predicted for this step: (x_g, x_p)."""
        x_g = torch.cat([c_in, style], dim=1)
        x_p = torch.cat([c_in, target, s, style, rd], dim=1)
        return x_g, x_p

    def foot_points(self, pos):
        """[B, J, 3] -> [B, 2, 2] (x, z) of the mid-foot of each foot."""
        pts = [(pos[:, a] + pos[:, t]) * 0.5 for a, t in zip(self.ankles, self.toes)]
        return torch.stack([p[:, [0, 2]] for p in pts], dim=1)

    def rollout(self, w, rng, teacher_p, train=True):
        """Runs one batch of windows; returns the loss terms (means)."""
        a = self.args
        B, T1 = w["state"].shape[:2]
        T = T1 - 1
        state = torch.as_tensor(w["state"])
        rd_true = torch.as_tensor(w["root_delta"])
        contact_clean = torch.as_tensor(w["contact"])
        pad_clean = torch.as_tensor(w["foot_pad"])
        yaw = torch.as_tensor(w["yaw"])
        yaw_ahead = torch.as_tensor(self.ds.t["yaw"][np.minimum(w["idx"] + LOOKAHEAD, w["clip_end"][:, None])])
        if train:
            contact_in = torch.as_tensor(jitter_contacts(w["contact"], rng))
            scale = torch.as_tensor(rng.uniform(0.9, 1.1, size=(B, 1, 1)).astype(np.float32))
            pad_in = pad_clean * scale + torch.as_tensor(rng.normal(0, 0.01, size=pad_clean.shape).astype(np.float32))
        else:
            contact_in, pad_in = contact_clean, pad_clean
        style = self.style_onehot(w["style"], rng if train else None)
        h_m = torch.zeros(2, B, self.move.hidden)
        h_g = torch.zeros(1, B, self.pose.gate_hidden)
        # Standing-start windows (locomotion only): from the standing pose
        # with no root motion, the networks' own predictions fed back from
        # the first step, as synthesis from standing runs.
        stand = torch.as_tensor(w["standing"])  # [B], 1 for a standing take's window
        is_standing = stand > 0.5
        ss = torch.zeros(B, dtype=torch.bool)
        if train and a.standing_start_fraction > 0:
            ss = torch.as_tensor(rng.random(B) < a.standing_start_fraction) & ~is_standing
        ss1 = ss.unsqueeze(1)
        s = torch.where(ss1, self.standing_state.unsqueeze(0), state[:, 0])
        rd_prev = torch.where(ss1, torch.zeros_like(rd_true[:, 0]), rd_true[:, 0])
        yaw_p = yaw[:, 0]
        preds_s, preds_rd, preds_yaw = [], [], []
        for t in range(T):
            warm = t < a.warmup_frames
            c_in, target, x_m = self.movement_input(contact_in[:, t + 1], pad_in[:, t + 1].reshape(B, 4),
                                                    yaw_ahead[:, t], yaw_p, rd_prev, style)
            rd, h_m = self.move(x_m, h_m)
            x_g, x_p = self.pose_inputs(c_in, target, s, style, rd)
            s_next, h_g, _ = self.pose(x_g, h_g, x_p)
            if not warm:
                preds_s.append(s_next)
                preds_rd.append(rd)
                preds_yaw.append(yaw_p)
            # Feed back: the prediction, or the truth (teacher forcing).
            use_true = warm or (train and rng.random() < teacher_p)
            if use_true:
                s = torch.where(ss1, s_next, state[:, t + 1])
                rd_prev = torch.where(ss1, rd, rd_true[:, t])
                yaw_p = torch.where(ss, yaw_p + rd[:, 2], yaw[:, t + 1])
            else:
                s = s_next
                rd_prev = rd
                yaw_p = yaw_p + rd[:, 2]
        # The losses, over all predicted steps at once (they do not feed the
        # rollout, so they need not be computed inside the loop).
        w0 = a.warmup_frames
        n = len(preds_s)
        flat = lambda x: x.reshape(B * n, *x.shape[2:])
        s_pred = torch.stack(preds_s, 1).reshape(B * n, -1)
        rd = torch.stack(preds_rd, 1).reshape(B * n, 3)
        yaw_p = torch.stack(preds_yaw, 1).reshape(B * n)
        s_true = flat(state[:, w0 + 1 : w0 + 1 + n])
        terms = {}
        nz = self.pose.state
        # Standing-start windows' losses fade in over their first frames.
        frames = torch.arange(1, n + 1, dtype=torch.float32) + w0
        fade = (frames / max(a.standing_start_ramp, 1)).clamp(max=1.0)
        tw = torch.where(ss1, fade.unsqueeze(0), torch.ones(1, n))  # [B, n]
        twf = tw.reshape(B * n, 1)
        # Standing windows train the lower body and the root only.
        standing = stand.repeat_interleave(n).unsqueeze(1)  # [B n, 1]
        m_state = (1.0 - standing * (1.0 - self.lower_state)) * twf  # [B n, D]
        m_joint = (1.0 - standing * (1.0 - self.lower_joints)) * twf  # [B n, J]
        terms["r"] = (m_state * (nz(s_pred) - nz(s_true)) ** 2).sum() / m_state.sum() \
            + (twf * (self.move.rd(rd) - self.move.rd(flat(rd_true[:, w0 : w0 + n]))) ** 2).sum() / twf.sum() / 3.0
        pos = self.fk(s_pred, self.J)
        pos_true = s_true[:, 6 * self.J : 9 * self.J].reshape(-1, self.J, 3)
        terms["fk"] = (m_joint * (((pos - pos_true) * DM) ** 2).sum(2)).sum() / m_joint.sum() / 3.0
        # Velocity and acceleration of every joint (feet weighted up), each
        # frame's positions carried into the previous frame's character
        # frame through the root motion: sudden jumps (pops at contact
        # changes) and damped motion both cost.
        rd_t = flat(rd_true[:, w0 : w0 + n])
        vp = self.velocities(pos.reshape(B, n, self.J, 3), rd.reshape(B, n, 3))
        vt = self.velocities(pos_true.reshape(B, n, self.J, 3), rd_t.reshape(B, n, 3))
        mj = (m_joint * self.joint_weight).reshape(B, n, self.J)
        terms["v"] = (mj[:, 1:] * ((vp - vt) ** 2).sum(3)).sum() / mj[:, 1:].sum()
        ap, at = vp[:, 1:] - vp[:, :-1], vt[:, 1:] - vt[:, :-1]
        terms["a"] = (mj[:, 2:] * ((ap - at) ** 2).sum(3)).sum() / mj[:, 2:].sum()
        # Arms' amplitude: per window and joint, the RMS acceleration against
        # the mocap's (locomotion windows only: standing takes gesture).
        arms = self.arm_joints
        wa = tw[:, 2:].unsqueeze(2)  # [B, n - 2, 1]
        rms = lambda acc: ((wa * (acc[:, :, arms] ** 2).sum(3)).sum(1) / wa.sum(1).clamp_min(1e-6)).clamp_min(1e-8).sqrt()
        loco = (~is_standing).float().unsqueeze(1)
        terms["amp"] = (loco * (rms(ap) - rms(at)) ** 2).sum() / (loco.sum() * len(arms)).clamp_min(1.0)
        # Facing of the predicted pose against the target (frame t+1).
        ul, ur, al, ar = self.facing_joints
        across = (pos[:, ul] - pos[:, ur]) + (pos[:, al] - pos[:, ar])
        fwd = torch.stack([-across[:, 2], across[:, 0]], dim=1)  # across x up -> (x, z)
        fwd = fwd / fwd.norm(dim=1, keepdim=True).clamp_min(1e-6)
        want = wrap(flat(yaw[:, w0 + 1 : w0 + 1 + n]) - (yaw_p + rd[:, 2]))
        terms["d"] = (twf[:, 0] * ((fwd[:, 0] - torch.sin(want)) ** 2 + (fwd[:, 1] - torch.cos(want)) ** 2)).mean()
        # Anti-sliding: feet in contact at t and t+1 stay put.
        both = flat(contact_clean[:, w0 : w0 + n] * contact_clean[:, w0 + 1 : w0 + 1 + n]) * twf
        feet_next = self.foot_points(pos)
        pad_t = from_pad(flat(pad_clean[:, w0 : w0 + n]).reshape(-1, 2, 2))
        pad_t1 = from_pad(flat(pad_clean[:, w0 + 1 : w0 + 1 + n]).reshape(-1, 2, 2))
        lc, lct = 0.0, 0.0
        for k in range(2):
            lc = lc + (both[:, k] * (((carry(feet_next[:, k], rd) - pad_t[:, k]) * DM) ** 2).sum(1)).mean()
            lct = lct + (both[:, k] * (((carry(pad_t1[:, k], rd) - pad_t[:, k]) * DM) ** 2).sum(1)).mean()
        terms["c"] = lc
        terms["ct"] = lct
        return terms

    def velocities(self, pos, rd):
        """[B, n, J, 3] positions, each in its own character frame, and the
        root motion [B, n, 3] into each frame -> [B, n - 1, J, 3] per-frame
        displacements (cm) expressed in the earlier frame."""
        p1, r = pos[:, 1:], rd[:, 1:]
        c, s = torch.cos(r[..., 2]).unsqueeze(2), torch.sin(r[..., 2]).unsqueeze(2)
        x, y, z = p1[..., 0], p1[..., 1], p1[..., 2]
        carried = torch.stack([x * c + z * s + r[..., 0:1], y, -x * s + z * c + r[..., 1:2]], dim=3)
        return (carried - pos[:, :-1]) * CM

    def weights(self):
        """The loss weights of this run: WEIGHTS with the arms' amplitude
        weight asked for, and the contact losses off in the ablation."""
        w = dict(WEIGHTS, amp=self.args.arms_amp_weight)
        if self.args.no_contact_losses:
            w["c"] = w["ct"] = 0.0
        return w

    def total(self, terms):
        w = self.weights()
        return sum(w[k] * terms[k] for k in w)

    def state_dict(self):
        return {"move": self.move.state_dict(), "pose": self.pose.state_dict(), "opt": self.opt.state_dict(),
                "step": self.step, "elapsed": self.elapsed}

    def load(self, d):
        self.move.load_state_dict(d["move"])
        self.pose.load_state_dict(d["pose"])
        self.opt.load_state_dict(d["opt"])
        self.step, self.elapsed = d["step"], d["elapsed"]


def main(argv=None):
    a = parse_args(argv)
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ds = Dataset(a.data, a.standing)
    tr = Trainer(a, ds)
    ckpt = out / "checkpoint.pt"
    log_path = out / "train_log.csv"
    if a.resume and ckpt.exists():
        tr.load(torch.load(ckpt, weights_only=False))
        print(f"resumed at step {tr.step}")
    else:
        if a.init_onnx:
            from . import init_onnx
            init_onnx.load(tr, a.init_onnx, keep_normalisers=a.init_onnx_normalisers)
        if log_path.exists():
            log_path.unlink()
    train_clips, val_clips = ds.clips(False), ds.clips(True) or ds.clips(False)
    stand_train = ds.clips(False, True)
    stand_val = ds.clips(True, True) or stand_train
    print(f"data: {len(train_clips)} train clips, {len(val_clips)} val clips, "
          f"{len(stand_train)} + {len(stand_val)} standing clips, state dim {ds.state_dim}, "
          f"{ds.n_styles} styles (incl. none)")
    print(f"parameters: movement {param_count(tr.move):,}, pose {param_count(tr.pose):,}")
    budget = a.minutes * 60.0
    val_rng = np.random.default_rng(12345)
    val_batch = ds.mixed_windows(val_clips, stand_val, a.window, 64, val_rng, a.standing_fraction)
    new_log = not log_path.exists()
    log = open(log_path, "a", newline="")
    writer = csv.writer(log)
    if new_log:
        writer.writerow(["step", "minutes", "split", "total"] + list(WEIGHTS))
    t0 = time.time() - tr.elapsed
    sched = torch.optim.lr_scheduler.LambdaLR(tr.opt, lambda s: 1.0)
    last_print = 0.0
    while True:
        elapsed = time.time() - t0
        frac = min(elapsed / budget, 1.0) if budget > 0 else 1.0
        if a.max_steps:
            frac = max(frac, tr.step / a.max_steps)
        if (a.max_steps and tr.step >= a.max_steps) or elapsed >= budget:
            break
        # Teacher forcing fades out over the first `--teacher-fraction` of
        # the budget (30 % by default); the learning rate follows a cosine
        # down to 5 %.
        teacher_p = max(0.0, 1.0 - frac / a.teacher_fraction) if a.teacher_fraction > 0 else 0.0
        lr = a.lr * (0.05 + 0.95 * 0.5 * (1 + math.cos(math.pi * frac)))
        # A warm start ramps the rate up over its first steps: Adam's first
        # updates (no gradient statistics yet) move every weight by about
        # the full rate, which would knock a trained model off its minimum.
        if a.init_onnx:
            lr *= min(1.0, (tr.step + 1) / WARM_START_RAMP_STEPS)
        for g in tr.opt.param_groups:
            g["lr"] = lr
        w = ds.mixed_windows(train_clips, stand_train, a.window, a.batch, rng, a.standing_fraction)
        terms = tr.rollout(w, rng, teacher_p, train=True)
        loss = tr.total(terms)
        tr.opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(list(tr.move.parameters()) + list(tr.pose.parameters()), 1.0)
        tr.opt.step()
        tr.step += 1
        tr.elapsed = time.time() - t0
        writer.writerow([tr.step, f"{tr.elapsed / 60:.3f}", "train", f"{float(loss.detach()):.5f}"] +
                        [f"{float(terms[k]):.5f}" for k in WEIGHTS])
        if tr.step % a.val_every == 0 or tr.step == 1:
            with torch.no_grad():
                vt = tr.rollout(val_batch, rng, 0.0, train=False)
            vl = tr.total(vt)
            writer.writerow([tr.step, f"{tr.elapsed / 60:.3f}", "val", f"{float(vl):.5f}"] +
                            [f"{float(vt[k]):.5f}" for k in WEIGHTS])
            log.flush()
            torch.save(tr.state_dict(), ckpt)
            print(f"step {tr.step} {tr.elapsed / 60:.1f} min  train {float(loss):.4f}  val {float(vl):.4f}  "
                  + "  ".join(f"{k}={float(vt[k]):.4f}" for k in WEIGHTS) + f"  tf={teacher_p:.2f}", flush=True)
        elif time.time() - last_print > 60:
            last_print = time.time()
            print(f"step {tr.step} {tr.elapsed / 60:.1f} min  train {float(loss):.4f}  tf={teacher_p:.2f}", flush=True)
    log.close()
    torch.save(tr.state_dict(), ckpt)
    settings = {k: v for k, v in vars(a).items()}
    settings["weights"] = tr.weights()
    export_mod.export(tr, ds, out, settings)
    print(f"done: {tr.step} steps in {tr.elapsed / 60:.1f} min -> {out}")


if __name__ == "__main__":
    main()
