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
import safetensors_io  # noqa: E402
from model import to_camera  # noqa: E402
from smpl import axis_angle_to_matrix, rot6d_to_matrix  # noqa: E402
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


def load_directions(path):
    """fit_directions.py's directions [k, d] (what vmp::Model loads as its fit directions)."""
    return torch.tensor(safetensors_io.load(path)[0]["directions"])


def gauss_newton_fit(gen, body, iterations=4, wz=0.01, scale=0.03, step=5e-2, damping=1e-3, attempts=4, directions=None,
                     wc=1.0):
    """The engine's fit (vmp/capture/image_point_fit.cpp), as a `refine`: the same objective as image_point_fit's
    (the engine's generator gives each clip the mean of its frames' betas, so the points are posed with it here
    too) by Levenberg-Marquardt: the latent's Jacobian by forward differences of `step`, the turn's (a rotation
    applied before the clip's) and the camera's by hand; a step is taken where it lowers the window's objective,
    else tried again with the damping 4 times larger (at most `attempts` times an iteration; a third after a
    success). The latent moves along the orthonormal rows of `directions` [k, d] (fit_directions.py), or along
    every axis where it is None. Beyond image_point_fit's objective, wc (1/T) sum_t |cam_t - cam_lifter_t|^2: once all
    of a window's points are far off the robust loss stops pulling, and a step could fling the camera away."""
    def points_of(mu, R):
        B, T = mu.shape[0], points_of.T
        valid = torch.ones(B, T, dtype=torch.bool)
        motion = gen(mu, valid)[0]
        motion = torch.cat([motion[..., :147], motion[..., 147:].mean(1, keepdim=True).expand_as(motion[..., 147:])], -1)
        motion = to_camera(motion, R[:, :2, :].reshape(B, 6).float(), valid)
        Rm = rot6d_to_matrix(motion[..., 3:147].reshape(B * T, 24, 6))
        betas = motion[..., 147:147 + body.S].reshape(B * T, -1)
        P = body_landmarks.landmarks_3d(body, Rm, betas).reshape(B, T, 33, 3)[:, :, BODY_POINTS]
        J0 = body.bones(Rm, betas)[0][:, 0].reshape(B, T, 3)
        return P.double(), J0.double()

    def refine(features, mu0, cam0, orient0):
        B, T = features.shape[:2]
        points_of.T = T
        D = torch.eye(mu0.shape[1]) if directions is None else directions.float()
        K, Z = len(BODY_POINTS), D.shape[0]
        seen = features.reshape(B, T, 33, 6)[:, :, BODY_POINTS].double()
        uv, vis = seen[..., :2], seen[..., 5]
        mu, R, cam = mu0.clone(), rot6d_to_matrix(orient0).double(), cam0.reshape(B, T, 3).double()

        cam_0 = cam.clone()

        def objective(P, cam, mu):
            r2 = ((cam[..., None, :1] * (P[..., :2] + cam[..., None, 1:]) - uv) ** 2).sum(-1)
            return (((r2 / (r2 + scale ** 2)) * vis).sum((1, 2)) / T + wz * ((mu - mu0).double() ** 2).sum(-1)
                    + wc * ((cam - cam_0) ** 2).sum((1, 2)) / T)

        with torch.no_grad():
            P, J0 = points_of(mu, R)
            loss, lam = objective(P, cam, mu), torch.full((B,), damping, dtype=torch.double)
            for _ in range(iterations):
                Pp, _ = points_of((mu[:, None, :] + step * D[None]).reshape(B * Z, -1), R.repeat_interleave(Z, 0))
                s = cam[..., 0][:, :, None, None]                                              # [B, T, 1, 1]
                e = s * (P[..., :2] + cam[..., None, 1:]) - uv                                 # [B, T, K, 2]
                J = torch.zeros(B, T, K, 2, Z + 3 + 3 * T, dtype=torch.double)
                J[..., :Z] = (s[:, None] * (Pp.reshape(B, Z, T, K, 3)[..., :2] - P[:, None, ..., :2]) / step).permute(0, 2, 3, 4, 1)
                Q = P - J0[:, :, None]
                for a in range(3):
                    J[..., Z + a] = s * torch.cross(torch.eye(3, dtype=torch.double)[a].expand_as(Q), Q, dim=-1)[..., :2]
                for t in range(T):
                    J[:, t, :, :, Z + 3 + 3 * t] = P[:, t, :, :2] + cam[:, t, None, 1:]
                    J[:, t, :, 0, Z + 4 + 3 * t] = cam[:, t, None, 0]
                    J[:, t, :, 1, Z + 5 + 3 * t] = cam[:, t, None, 0]
                r2 = (e ** 2).sum(-1, keepdim=True)
                w = (vis[..., None] * scale ** 2 / (r2 + scale ** 2) ** 2 / T).expand(B, T, K, 2).reshape(B, -1)
                Jf = J.reshape(B, T * K * 2, -1)
                H = Jf.transpose(1, 2) @ (w[..., None] * Jf)
                g = (Jf.transpose(1, 2) @ (w * e.reshape(B, -1))[..., None])[..., 0]
                H[:, range(Z), range(Z)] += wz
                g[:, :Z] += wz * ((mu - mu0) @ D.T).double()
                n = H.shape[1]
                H[:, range(Z + 3, n), range(Z + 3, n)] += wc / T
                g[:, Z + 3:] += wc / T * (cam - cam_0).reshape(B, -1)
                pending = torch.ones(B, dtype=torch.bool)
                for _ in range(attempts):
                    if not pending.any():
                        break
                    diag = torch.diagonal(H, dim1=1, dim2=2)
                    A = H + torch.diag_embed(lam[:, None] * diag + 1e-9)
                    d = -torch.linalg.solve(A, g[..., None])[..., 0]
                    mu_t = mu + d[:, :Z].float() @ D
                    R_t = axis_angle_to_matrix(d[:, Z:Z + 3].float()).double() @ R
                    cam_t = cam + d[:, Z + 3:].reshape(B, T, 3)
                    P_t, J0_t = points_of(mu_t, R_t)
                    loss_t = objective(P_t, cam_t, mu_t)
                    better = pending & (loss_t < loss)
                    b3 = better[:, None, None]
                    mu, R, cam = torch.where(better[:, None], mu_t, mu), torch.where(b3, R_t, R), torch.where(b3, cam_t, cam)
                    P, J0 = torch.where(better[:, None, None, None], P_t, P), torch.where(b3, J0_t, J0)
                    loss = torch.where(better, loss_t, loss)
                    lam = torch.where(better, lam / 3, torch.where(pending, lam * 4, lam))
                    pending = pending & ~better
        return mu, cam.float().reshape(cam0.shape), R[:, :2, :].reshape(B, 6).float()
    return refine


def main():
    ap = held_out_arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=80, help="Adam steps a window")
    ap.add_argument("--lr", type=float, default=0.02)
    ap.add_argument("--wz", type=float, default=0.01, help="weight of |mu - mu_lifter|^2")
    ap.add_argument("--scale", type=float, default=0.03, help="the robust loss's scale, box units")
    ap.add_argument("--limit", type=int, default=0, help="only the first N views")
    ap.add_argument("--batch", type=int, default=1, help="views fitted together (each on its own)")
    ap.add_argument("--gauss-newton", type=int, default=0, metavar="N",
                    help="fit as the engine does (`vmp capture --fit N`): N Gauss-Newton steps instead of Adam")
    ap.add_argument("--directions", metavar="FILE",
                    help="with --gauss-newton: move the latent along these directions (fit_directions.py's file) only")
    ap.add_argument("--k", type=int, default=0, help="with --directions: only the first k of them")
    ap.add_argument("--wc", type=float, default=1.0,
                    help="with --gauss-newton: weight of |cam - cam_lifter|^2, averaged over the frames")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    enc, gen = lifter_and_generator(a.model, a.prior)
    for p in gen.parameters():
        p.requires_grad_(False)
    body = Body(a.body)
    held = load_rendered(a.holdout, body, prior_encoder(a.prior), limit=a.limit)
    if a.gauss_newton:
        directions = None
        if a.directions:
            directions = load_directions(a.directions)[: a.k or None]
        fit = gauss_newton_fit(gen, body, a.gauss_newton, a.wz, a.scale, directions=directions, wc=a.wc)
        how = (f"{a.gauss_newton} Gauss-Newton steps a window (wz {a.wz}, scale {a.scale}, latent directions "
               f"{'all' if directions is None else directions.shape[0]})")
    else:
        fit = image_point_fit(gen, body, a.steps, a.lr, a.wz, a.scale)
        how = f"{a.steps} Adam steps a window (lr {a.lr}, wz {a.wz}, scale {a.scale})"
    print(f"{held['f_bp'].shape[0]} views of {a.holdout}, the lifter {a.model}, {how}")
    for name, mirror, refine in (("as the lifter is", False, None), ("fitted", False, fit),
                                 ("averaged with the mirror image", True, None),
                                 ("both passes fitted, then averaged", True, fit)):
        t0 = time.time()
        e = evaluate(enc, gen, body, held, mirror_average=mirror, refine=refine, batch=a.batch)
        report(f"{name} ({time.time() - t0:.0f} s)", e)


if __name__ == "__main__":
    main()
