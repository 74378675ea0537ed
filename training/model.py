"""The movement and pose networks (paper-notes.md), with normalisation baked
in so that the exported ONNX takes and gives raw features.

Per-frame inputs (feature layout version 1, mirrored in Rust `core::synth`):
  contact  [6]  left flag, right flag, left pad x, y, right pad x, y
                (pad position zero where the foot is not in contact; pad
                coordinates: x right, y forward, metres, character frame of
                the frame being predicted)
  target   [2]  sin, cos of the target facing LOOKAHEAD frames ahead,
                relative to the current facing, clamped to +-MAX_TURN
  style    [S]  one-hot, index 0 = no style
  root_delta [3] (dx_left, dz_forward, dyaw) of the previous step
  state    [D]  character state (core::pose)
"""

import math

import torch
from torch import nn

LOOKAHEAD = 10
MAX_TURN = 1.2  # radians
CONTACT_DIM = 6
TARGET_DIM = 2


class Normalizer(nn.Module):
    def __init__(self, mean, std):
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))

    def forward(self, x):
        return (x - self.mean) / self.std

    def inverse(self, x):
        return x * self.std + self.mean


def contact_scale(pad_std):
    """Normaliser of the contact input: flags as they are, pads by their std."""
    mean = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    std = [1.0, 1.0] + [float(s) for s in pad_std]
    return mean, std


class MovementNet(nn.Module):
    """2 GRU layers: previous root motion and the next foot contacts in,
    next root motion out."""

    def __init__(self, n_styles, rd_mean, rd_std, pad_std, hidden=128):
        super().__init__()
        self.n_styles = n_styles
        self.hidden = hidden
        self.rd = Normalizer(rd_mean, rd_std)
        self.contact = Normalizer(*contact_scale(pad_std))
        self.input_dim = 3 + CONTACT_DIM + TARGET_DIM + n_styles
        self.gru = nn.GRU(self.input_dim, hidden, num_layers=2, batch_first=True)
        self.out = nn.Sequential(nn.Linear(hidden, 64), nn.ELU(), nn.Linear(64, 3))

    def forward(self, x, h):
        """x: [B, input_dim] raw; h: [2, B, hidden]. Returns raw root delta."""
        rd, c, rest = x[:, :3], x[:, 3 : 3 + CONTACT_DIM], x[:, 3 + CONTACT_DIM :]
        z = torch.cat([self.rd(rd), self.contact(c), rest], dim=1)
        y, h = self.gru(z.unsqueeze(1), h)
        return self.rd.inverse(self.out(y[:, 0])), h


class MoELayer(nn.Module):
    """A fully connected layer whose weights are K experts blended by the
    gating weights, computed as kron(a, x) @ W_stacked (exact, one matmul)."""

    def __init__(self, k, n_in, n_out):
        super().__init__()
        self.k, self.n_in, self.n_out = k, n_in, n_out
        self.w = nn.Parameter(torch.randn(k * n_in, n_out) * math.sqrt(2.0 / (n_in + n_out)))
        self.b = nn.Parameter(torch.zeros(k, n_out))

    def forward(self, x, a):
        kx = (a.unsqueeze(2) * x.unsqueeze(1)).reshape(x.shape[0], self.k * self.n_in)
        return kx @ self.w + a @ self.b


class PoseNet(nn.Module):
    """Gating GRU on the contacts (and style) -> K expert weights; a 2-hidden-
    layer generator blended from the experts: contacts, target facing,
    current state, style and root motion in, next state out."""

    def __init__(self, n_styles, state_mean, state_std, pad_std, rd_mean, rd_std,
                 experts=8, hidden=256, gate_hidden=32):
        super().__init__()
        self.n_styles = n_styles
        self.experts = experts
        self.gate_hidden = gate_hidden
        self.state = Normalizer(state_mean, state_std)
        self.contact = Normalizer(*contact_scale(pad_std))
        self.rd = Normalizer(rd_mean, rd_std)
        self.state_dim = len(state_mean)
        self.gate_input_dim = CONTACT_DIM + n_styles
        self.input_dim = CONTACT_DIM + TARGET_DIM + self.state_dim + n_styles + 3
        self.gate = nn.GRU(self.gate_input_dim, gate_hidden, num_layers=1, batch_first=True)
        self.gate_out = nn.Linear(gate_hidden, experts)
        self.l1 = MoELayer(experts, self.input_dim, hidden)
        self.l2 = MoELayer(experts, hidden, hidden)
        self.l3 = MoELayer(experts, hidden, self.state_dim)
        self.act = nn.ELU()

    def forward(self, x_gate, h, x):
        """x_gate: [B, gate_input_dim]; h: [1, B, gate_hidden];
        x: [B, input_dim] = contact, target, state, style, root delta (raw).
        Returns (next state raw, h, expert weights)."""
        g = torch.cat([self.contact(x_gate[:, :CONTACT_DIM]), x_gate[:, CONTACT_DIM:]], dim=1)
        y, h = self.gate(g.unsqueeze(1), h)
        a = torch.softmax(self.gate_out(y[:, 0]), dim=1)
        o = 0
        c = x[:, o : o + CONTACT_DIM]; o += CONTACT_DIM
        t = x[:, o : o + TARGET_DIM]; o += TARGET_DIM
        s = x[:, o : o + self.state_dim]; o += self.state_dim
        st = x[:, o : o + self.n_styles]; o += self.n_styles
        rd = x[:, o : o + 3]
        z = torch.cat([self.contact(c), t, self.state(s), st, self.rd(rd)], dim=1)
        z = self.act(self.l1(z, a))
        z = self.act(self.l2(z, a))
        return self.state.inverse(self.l3(z, a)), h, a


def rot6d_to_matrix(v):
    """[..., 6] -> [..., 3, 3] by Gram-Schmidt; columns x, y, z (as Rust)."""
    a, b = v[..., :3], v[..., 3:]
    x = a / a.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    b = b - (x * b).sum(-1, keepdim=True) * x
    y = b / b.norm(dim=-1, keepdim=True).clamp_min(1e-8)
    z = torch.cross(x, y, dim=-1)
    return torch.stack([x, y, z], dim=-1)


class ForwardKinematics(nn.Module):
    """Joint positions (character frame) from a state's rotations and the
    hips position: the differentiable FK layer of the losses."""

    def __init__(self, parents, offsets):
        super().__init__()
        self.parents = [int(p) for p in parents]
        self.register_buffer("offsets", torch.as_tensor(offsets, dtype=torch.float32))

    def forward(self, state, n_joints):
        rot = rot6d_to_matrix(state[:, : 6 * n_joints].reshape(-1, n_joints, 6))
        hips = state[:, 6 * n_joints : 6 * n_joints + 3]
        world_r, world_p = [], []
        for j, p in enumerate(self.parents):
            if p < 0:
                world_r.append(rot[:, j])
                world_p.append(hips)
            else:
                world_r.append(world_r[p] @ rot[:, j])
                world_p.append(world_p[p] + (world_r[p] @ self.offsets[j].unsqueeze(-1)).squeeze(-1))
        return torch.stack(world_p, dim=1)


def param_count(m):
    return sum(p.numel() for p in m.parameters())
