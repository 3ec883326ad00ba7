#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The prior's latent fitted to a motion (vmp/model/motion_fit.h; docs/MODEL.md, "Rectify"): from the motion
encoder's mean, each window's latent moves to put the decoded motion's joints where the given motion's are,
under the prior's N(0, I). This file is the reference of the engine's fit and the measurement that chose its
settings, on a split's windows (non-overlapping 32-frame windows at canonical heading, the last one ending on
the clip's last frame):

    /usr/bin/python3 vmp/reference/fit_motion.py --dataset build/dataset --prior vmp/data/prior --split train \\
        --every 12 [--noise] [--iterations 12] [--jacobian-every 3] [--wz 3e-5] [--wr 0.01]

prints the mean joint error (pelvis-aligned, posed without translation, mm) and the mean turn of the joints'
rotations (degrees) of the encoder's mean and of the fitted latent per source, against the clean windows (with
--noise, the windows are the README's noisy copy: 0.1 rad on every axis-angle component, 2 cm on the
translation, and the fit is to them).

The objective, per window of T frames: (1/T) sum_t |r_t(z) - r_t(target)|^2 + wz |z|^2, r_t the joints 1-23
posed without translation minus the pelvis (metres; the target's shape for both), the translation, and sqrt(wr)
times each joint's rotation matrix (the hands', feet's and head's own turns move no joint).
Levenberg-Marquardt: the Jacobian by forward differences of `step` along the orthonormal rows of `directions`
(fit_directions.py) or every axis; a step is taken where it lowers the window's objective, else tried again
with the damping 4 times larger (at most 4 times an iteration; a third after a success). The Jacobian is taken
afresh every `jacobian_every` steps and carried through the steps between by Broyden's rank-one update: each
trial's residuals give the secant J <- J + (dr - J d) d^T / |d|^2 (Madsen, Nielsen and Tingleff, "Methods for
non-linear least squares problems", 2004, section 3.4), one decode a trial in place of K.
"""
import argparse
import json
import math
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from smpl import axis_angle_to_matrix, rot6d_to_matrix  # noqa: E402
from train_prior import Body, rot6d  # noqa: E402
from train_video import load_generator, prior_encoder  # noqa: E402


def residuals(body, motion, shape, wr=0.0):
    """Rows [B, T, 157] posed on `shape` [B, 10] -> [B, T, 288]: joints 1-23 minus the pelvis, the translation,
    then sqrt(wr) times each joint's rotation matrix."""
    B, T = motion.shape[:2]
    R = rot6d_to_matrix(motion[..., 3:147].reshape(B * T, 24, 6))
    betas = shape[:, None, :body.S].expand(B, T, body.S).reshape(B * T, body.S)
    _, _, G_t = body.bones(R, betas)
    joints = (G_t[:, 1:] - G_t[:, :1]).reshape(B, T, 69)
    return torch.cat([joints, motion[..., :3], math.sqrt(wr) * R.reshape(B, T, 216)], -1).double()


def gauss_newton_motion_fit(gen, body, target, lengths, mu0, directions=None, iterations=12, wz=3e-5, wr=0.01,
                            step=5e-2, damping=1e-3, attempts=4, jacobian_every=3):
    """target [B, T, 157], lengths [B] (each window's real frames), mu0 [B, d] -> the fitted latents [B, d].
    The Jacobian by forward differences every `jacobian_every` steps; in the steps between, Broyden's rank-one
    update of it from each trial step (the secant through the trial's residuals)."""
    B, T = target.shape[:2]
    valid = torch.arange(T)[None] < torch.as_tensor(lengths)[:, None]
    frames = valid.sum(1).double()
    D = torch.eye(mu0.shape[1]) if directions is None else directions.float()
    K = D.shape[0]
    shape = target[:, 0, 147:157]
    mask = valid[..., None].double()
    want = residuals(body, target, shape, wr) * mask

    def decoded(mu):
        per = len(mu) // B  # latents a window: 1, or K perturbed ones
        v = valid.repeat_interleave(per, 0)
        return residuals(body, gen(mu, v)[0], shape.repeat_interleave(per, 0), wr) * mask.repeat_interleave(per, 0)

    def objective(now, mu):
        return ((now - want) ** 2).sum((1, 2)) / frames + wz * (mu.double() ** 2).sum(-1)

    with torch.no_grad():
        mu = mu0.clone()
        now = decoded(mu)
        loss, lam = objective(now, mu), torch.full((B,), damping, dtype=torch.double)
        for it in range(iterations):
            if it % jacobian_every == 0:
                there = decoded((mu[:, None, :] + step * D[None]).reshape(B * K, -1)).reshape(B, K, -1)
                J = (there - now.reshape(B, 1, -1)) / step                                # [B, K, R]
            H = J @ J.transpose(1, 2) / frames[:, None, None]
            g = (J @ (now - want).reshape(B, -1, 1))[..., 0] / frames[:, None]
            H = H + wz * torch.eye(K, dtype=torch.double)
            g = g + wz * (mu @ D.T).double()
            pending = torch.ones(B, dtype=torch.bool)
            for _ in range(attempts):
                if not pending.any():
                    break
                A = H + torch.diag_embed(lam[:, None] * torch.diagonal(H, dim1=1, dim2=2) + 1e-9)
                d = -torch.linalg.solve(A, g[..., None])[..., 0]
                mu_t = mu + d.float() @ D
                now_t = decoded(mu_t)
                loss_t = objective(now_t, mu_t)
                if jacobian_every > 1:  # the secant from the current point through the trial (Broyden)
                    miss = (now_t - now).reshape(B, -1) - (d[:, None, :] @ J)[:, 0]
                    upd = d[:, :, None] * miss[:, None, :] / (d * d).sum(-1)[:, None, None]
                    J = J + torch.where(pending[:, None, None], upd, torch.zeros_like(upd))
                better = pending & (loss_t < loss)
                mu = torch.where(better[:, None], mu_t, mu)
                now = torch.where(better[:, None, None], now_t, now)
                loss = torch.where(better, loss_t, loss)
                lam = torch.where(better, lam / 3, torch.where(pending, lam * 4, lam))
                pending = pending & ~better
    return mu


def split_windows(dataset, split, every, noise, T=32):
    """(windows fed to the prior [N, T, 157], the clean windows [N, T, 157], each window's source): a split's
    clips (every `every`-th file by name) cut into T-frame windows at the heading of the fed window's first frame."""
    with open(os.path.join(dataset, "dataset.json")) as f:
        doc = json.load(f)
    fed, clean, source = [], [], []
    clips = sorted((c for c in doc["clips"] if c["split"] == split and c["frames"] >= T), key=lambda c: c["file"])
    for i, c in enumerate(clips[::every]):
        d = np.load(os.path.join(dataset, c["file"]))
        poses, trans = torch.tensor(d["poses"]).float(), torch.tensor(d["trans"]).float()
        noisy_poses, noisy_trans = poses, trans
        if noise:
            g = torch.Generator().manual_seed(i)
            noisy_poses = poses + 0.1 * torch.randn(poses.shape, generator=g)
            noisy_trans = trans + 0.02 * torch.randn(trans.shape, generator=g)
        n = poses.shape[0]
        starts = list(range(0, n - T + 1, T))
        if starts[-1] != n - T:
            starts.append(n - T)
        for s in starts:
            rows = []
            for p, tr in ((noisy_poses, noisy_trans), (poses, trans)):
                R = axis_angle_to_matrix(p[s:s + T].reshape(-1, 24, 3))
                rows.append((R, tr[s:s + T] - tr[s]))
            f = rows[0][0][0, 0] @ torch.tensor([0.0, 0.0, 1.0])
            Ry = axis_angle_to_matrix(torch.tensor([[0.0, -math.atan2(f[0].item(), f[2].item()), 0.0]]))[0]
            for (R, tr), out in zip(rows, (fed, clean)):
                R = R.clone()
                R[:, 0] = Ry @ R[:, 0]
                out.append(torch.cat([tr @ Ry.T, rot6d(R).reshape(T, 144), torch.zeros(T, 10)], 1))
            source.append(c["group"])
    return torch.stack(fed), torch.stack(clean), source


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--prior", required=True, help="model folder: motion_encoder, motion_generator (fit_directions)")
    ap.add_argument("--body", default=None, help="body .safetensors (default: the prior folder's body.safetensors)")
    ap.add_argument("--split", default="train")
    ap.add_argument("--every", type=int, default=1, help="every n-th clip of the split")
    ap.add_argument("--noise", action="store_true")
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--wz", type=float, default=3e-5)
    ap.add_argument("--wr", type=float, default=0.01, help="the rotations' weight")
    ap.add_argument("--every-axis", action="store_true")
    ap.add_argument("--jacobian-every", type=int, default=3, help="forward differences every N steps, Broyden between")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    body_path = a.body or os.path.join(a.prior, "body.safetensors")
    if not os.path.exists(body_path):
        sys.exit(f"fit_motion: no body {body_path} (--body FILE; `vmp init-model -o DIR` writes one)")
    body = Body(body_path)
    enc, gen = prior_encoder(a.prior), load_generator(a.prior)[0]
    path = os.path.join(a.prior, "fit_directions.safetensors")
    directions = None
    if os.path.exists(path) and not a.every_axis:
        directions = torch.tensor(np.array(safetensors_io.load(path)[0]["directions"]), dtype=torch.float32)
    fed, clean, source = split_windows(a.dataset, a.split, a.every, a.noise)
    N, T = fed.shape[:2]
    valid = torch.ones(N, T, dtype=torch.bool)
    with torch.no_grad():
        mu = torch.cat([enc(fed[i:i + 256], valid[i:i + 256])[0] for i in range(0, N, 256)])
        truth = residuals(body, clean, clean[:, 0, 147:157])[..., :69].reshape(N, T, 23, 3)
    fitted = torch.cat([gauss_newton_motion_fit(gen, body, fed[i:i + 128], [T] * len(fed[i:i + 128]), mu[i:i + 128],
                                                directions, a.iterations, a.wz, a.wr,
                                                jacobian_every=a.jacobian_every) for i in range(0, N, 128)])

    def error(z):
        with torch.no_grad():
            m = torch.cat([gen(z[i:i + 256], valid[i:i + 256])[0] for i in range(0, N, 256)])
            j = residuals(body, m, clean[:, 0, 147:157])[..., :69].reshape(N, T, 23, 3)
            # SMPL's 24 joints, the pelvis at zero error; and the mean turn of every joint from the clean one
            Rm = rot6d_to_matrix(m[..., 3:147].reshape(N, T, 24, 6))
            Rc = rot6d_to_matrix(clean[..., 3:147].reshape(N, T, 24, 6))
            cos = ((Rm * Rc).sum((-1, -2)) - 1) / 2
            turn = torch.rad2deg(torch.acos(cos.clamp(-1, 1))).mean((1, 2))
            return ((j - truth).norm(dim=-1).sum(-1) / 24).mean(-1) * 1000, turn

    print(f"fit_motion: {N} windows of {a.split} ({'noisy' if a.noise else 'clean'}), "
          f"{directions.shape[0] if directions is not None else 'every'} directions, {a.iterations} steps, wz {a.wz}, wr {a.wr}")
    for name, z in (("encoder mean", mu), ("fitted", fitted)):
        e, turn = error(z)
        per = {s: float(e[[i for i in range(N) if source[i] == s]].mean()) for s in sorted(set(source))}
        print(f"  {name:12s} all {float(e.mean()):.1f} mm, {float(turn.mean()):.1f} deg  " +
              "  ".join(f"{k} {v:.1f}" for k, v in per.items()))


if __name__ == "__main__":
    main()
