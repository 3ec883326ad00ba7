#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Where a landmark lifter's error on held-out rendered views comes from (docs/BLAZEPOSE.md, "Where the error
comes from"): the same views scored as train_landmarks.py scores them, then with one part replaced by the truth
or by a cleaner input, so that each row says how much that part costs.

    /usr/bin/python3 vmp/reference/lifter_diagnosis.py --holdout build/lm_views_held --model vmp/data/capture \\
        --prior vmp/data/prior --body build/random/body.safetensors

Rows (MPJPE pelvis-aligned and PA-MPJPE over SMPL's 24 joints, mean and median over the views):
  - as scored: BlazePose's features, the lifter's latent and clip rotation;
  - the true clip rotation: the lifter's latent, the rotation of the truth;
  - the true latent: the prior's encoder on the true motion, the lifter's rotation;
  - the prior's floor: both true;
  - clean landmarks: the lifter on the geometric features of the same views (BlazePose's points placed on the
    body and projected by the view's own camera, world points exact): what the lifter does with a perfect
    detector;
  - geometric image points: BlazePose's world points and visibility, the image points of the clean landmarks;
  - exact world points: BlazePose's image points and visibility, the world points of the clean landmarks (which
    of BlazePose's two outputs costs the lifter more);
  - mirror-averaged: what `vmp capture` does by default (train_landmarks.captured): the mean of the camera-frame
    motions from the features and from their mirror image, the mirrored one mirrored back.
and the clip rotation's error in degrees (the best rotation between the decoded and true joints over the clip).
"""
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from metrics import mpjpe, pa_mpjpe  # noqa: E402
from train_landmarks import captured, held_out_arguments, lifter_and_generator, load_rendered  # noqa: E402
from train_prior import Body  # noqa: E402
from train_video import decode_and_project, prior_encoder  # noqa: E402


def clip_rotation_error_deg(j, jt):
    """The angle of the best rotation taking the decoded joints onto the true ones, pooled over the clip."""
    a = (j - j[:, :1]).reshape(-1, 3).double()
    b = (jt - jt[:, :1]).reshape(-1, 3).double()
    u, _, vt = torch.linalg.svd(a.T @ b)
    d = torch.sign(torch.det(vt.T @ u.T)).item()
    r = vt.T @ torch.diag(torch.tensor([1.0, 1.0, d], dtype=torch.double)) @ u.T
    return float(np.degrees(np.arccos(np.clip((torch.trace(r).item() - 1) / 2, -1, 1))))


def main():
    a = held_out_arguments(__doc__.split("\n\n")[0]).parse_args()
    torch.set_num_threads(a.threads)
    enc, gen = lifter_and_generator(a.model, a.prior)
    body = Body(a.body)
    held = load_rendered(a.holdout, body, prior_encoder(a.prior))
    n, T = held["f_bp"].shape[:2]
    valid = torch.ones(1, T, dtype=torch.bool)

    def joints(mu, orient):
        return decode_and_project(gen, body, mu, orient, valid, torch.ones(1, T, 3))[1][0]

    def lifted(features):
        mu, _, _, _, orient = enc(features, valid)
        return mu, orient

    def swapped(i, group):
        """View i's BlazePose features with one group of channels (image: u, v; world: wx, wy, wz) geometric."""
        f, g = held["f_bp"][i:i + 1].reshape(1, T, 33, 6).clone(), held["f_geo"][i:i + 1].reshape(1, T, 33, 6)
        channels = slice(0, 2) if group == "image" else slice(2, 5)
        f[..., channels] = g[..., channels]
        return f.flatten(-2)

    names = ["as scored", "the true clip rotation", "the true latent", "the prior's floor (both true)",
             "clean landmarks (geometric features)", "geometric image points", "exact world points", "mirror-averaged"]
    rows, rot_err = [], []
    with torch.no_grad():
        for i in range(n):
            jt = held["X"][i]
            mu_t, orient_t = held["mu"][i:i + 1], held["R"][i:i + 1, :2, :].reshape(1, 6)
            mu, orient = lifted(held["f_bp"][i:i + 1])
            j = joints(mu, orient)
            preds = [j, joints(mu, orient_t), joints(mu_t, orient), joints(mu_t, orient_t),
                     joints(*lifted(held["f_geo"][i:i + 1])), joints(*lifted(swapped(i, "image"))),
                     joints(*lifted(swapped(i, "world"))),
                     captured(enc, gen, body, held["f_bp"][i:i + 1], valid, mirror_average=True)[1][0]]
            rows.append([[mpjpe(p, jt).item() * 1000, pa_mpjpe(p.double(), jt.double()).item() * 1000] for p in preds])
            rot_err.append(clip_rotation_error_deg(j, jt))
    r = np.array(rows)
    print(f"{n} held-out views of {a.holdout}, the lifter {a.model}:")
    print(f"  {'':40s} {'MPJPE mean / median':>22s} {'PA-MPJPE mean / median':>24s}")
    for k, name in enumerate(names):
        print(f"  {name:40s} {r[:, k, 0].mean():10.1f} / {np.median(r[:, k, 0]):6.1f} mm "
              f"{r[:, k, 1].mean():10.1f} / {np.median(r[:, k, 1]):6.1f} mm")
    e = np.array(rot_err)
    print(f"  clip rotation error: median {np.median(e):.1f} deg, mean {e.mean():.1f}, over 90 deg (facing the wrong "
          f"way) in {int((e > 90).sum())} of {n} views")


if __name__ == "__main__":
    main()
