#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""An experiment beyond the lifter (docs/BLAZEPOSE.md, "Fitting to BlazePose's image points"): each window's
latent, clip rotation and camera, as the lifter gives them, fitted to BlazePose's own image points under the
prior, then scored on held-out views as train_landmarks.py scores the lifter (one pass, and averaged with the
mirror image as `vmp capture` runs by default; each pass fitted on its own). Not in the engine.

    /usr/bin/python3 vmp/reference/fit_landmarks.py --holdout build/lm_views_held --model vmp/data/capture \\
        --prior vmp/data/prior --body build/random/body.safetensors

The objective, per window of T frames: (1/T) sum over frames and BlazePose's body points (11-32: shoulders to
toes; the face is left out) of visibility * rho(|box point - BlazePose's point|^2), rho(r2) = r2 / (r2 + s^2)
(Geman-McClure, s = 0.03 box units: BlazePose's image points are a few pixels off at the median and far off
now and then), plus wz |mu - mu_lifter|^2. The box points are body_landmarks.py's 33 points on the decoded,
posed body, through the window's weak-perspective camera. Minimised by Adam (autograd through the frozen
generator and the body).
"""
import os
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import body_landmarks  # noqa: E402
from model import to_camera  # noqa: E402
from smpl import rot6d_to_matrix  # noqa: E402
from train_landmarks import evaluate, held_out_arguments, lifter_and_generator, load_rendered, report  # noqa: E402
from train_prior import Body  # noqa: E402
from train_video import prior_encoder  # noqa: E402

BODY_POINTS = list(range(11, 33))


def image_point_fit(gen, body, steps=80, lr=0.02, wz=0.01, scale=0.03):
    """A `refine` for train_landmarks.window_in_camera: (features [B, T, 198], mu, cam, orient) -> the fitted
    (mu, cam, orient), shaped as given."""
    def refine(features, mu0, cam0, orient0):
        B, T = features.shape[:2]
        valid = torch.ones(B, T, dtype=torch.bool)
        points = features.reshape(B, T, 33, 6)[:, :, BODY_POINTS]
        uv, vis = points[..., :2], points[..., 5]
        mu, cam, orient = mu0.clone(), cam0.reshape(B, T, 3).clone(), orient0.clone()
        with torch.enable_grad():
            for t in (mu, cam, orient):
                t.requires_grad_(True)
            opt = torch.optim.Adam([mu, cam, orient], lr=lr)
            for _ in range(steps):
                opt.zero_grad()
                motion = to_camera(gen(mu, valid)[0], orient, valid)
                R = rot6d_to_matrix(motion[..., 3:147].reshape(B * T, 24, 6))
                P = body_landmarks.landmarks_3d(body, R, motion[..., 147:147 + body.S].reshape(B * T, -1))
                P = P.reshape(B, T, 33, 3)[:, :, BODY_POINTS]
                box = cam[..., None, :1] * (P[..., :2] + cam[..., None, 1:])
                r2 = ((box - uv) ** 2).sum(-1)
                loss = ((r2 / (r2 + scale ** 2)) * vis).sum((1, 2)) / T + wz * ((mu - mu0) ** 2).sum(-1)
                loss.sum().backward()
                opt.step()
        return mu.detach(), cam.detach().reshape(cam0.shape), orient.detach()
    return refine


def main():
    ap = held_out_arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=80, help="Adam steps a window")
    ap.add_argument("--lr", type=float, default=0.02)
    ap.add_argument("--wz", type=float, default=0.01, help="weight of |mu - mu_lifter|^2")
    ap.add_argument("--scale", type=float, default=0.03, help="the robust loss's scale, box units")
    ap.add_argument("--limit", type=int, default=0, help="only the first N views")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    enc, gen = lifter_and_generator(a.model, a.prior)
    for p in gen.parameters():
        p.requires_grad_(False)
    body = Body(a.body)
    held = load_rendered(a.holdout, body, prior_encoder(a.prior), limit=a.limit)
    fit = image_point_fit(gen, body, a.steps, a.lr, a.wz, a.scale)
    print(f"{held['f_bp'].shape[0]} views of {a.holdout}, the lifter {a.model}, {a.steps} Adam steps a window "
          f"(lr {a.lr}, wz {a.wz}, scale {a.scale})")
    for name, mirror, refine in (("as the lifter is", False, None), ("fitted", False, fit),
                                 ("averaged with the mirror image", True, None),
                                 ("both passes fitted, then averaged", True, fit)):
        t0 = time.time()
        e = evaluate(enc, gen, body, held, mirror_average=mirror, refine=refine)
        report(f"{name} ({time.time() - t0:.0f} s)", e)


if __name__ == "__main__":
    main()
