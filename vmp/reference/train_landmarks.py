#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Stage II for the landmark lifter (model.LandmarkVideoEncoder, config kind "landmarks"): BlazePose's 33
landmarks a frame into the prior's latent space, the clip rotation and a camera per frame.

    ./build/vmp/vmp synth $(cat VALIDATION_CLIPS) -o build/lm_views_held --views 120 --frames 32 --size 256 \\
        --landmarks full --seed 1
    ./build/vmp/vmp synth $(cat TRAIN_CLIPS) -o build/lm_views_train --views 400 --frames 32 --size 256 \\
        --landmarks full --seed 0
    /usr/bin/python3 vmp/reference/train_landmarks.py --dataset build/dataset --rendered build/lm_views_train \\
        --holdout build/lm_views_held --prior vmp/data/prior --body build/random/body.safetensors --out build/lifter

Each step's batch is half rendered views (`vmp synth --landmarks`: the randomised scenes through the engine's
BlazePose, tracked and smoothed as capture runs it), so that the lifter learns the detector's real errors,
and half geometric views: a training window of the dataset (mirrored, speed-changed, as the prior trains),
a random body shape and camera (orthographic a quarter of the time, else a pinhole 2.5-10 m away; yaw any,
pitch -15..35 degrees, roll ~5 degrees, as `vmp synth` draws them), BlazePose's points placed on the body
(body_landmarks.py) and projected, plus the residual track (BlazePose's features minus the geometric
features of the same view) of a random rendered training view: its per-landmark bias, its time
correlation and its visibility numbers. Losses (as train_lifter.py): mu against the prior's motion
encoder on the true motion, the clip rotation, 100 L_2D for the camera head in the landmarks' box.
Held-out: the rendered views of validation takes (never trained on by either stage), BlazePose's own
features, z = mu through the prior's generator: MPJPE (pelvis-aligned), PA-MPJPE, 2-D (crop px),
acceleration error; and beside it BlazePose's world points scored directly on the 12 points that are
SMPL joints (body_landmarks.TO_SMPL), hips-centred, with the capture scored the same way.
"""
import argparse
import glob
import json
import os
import random
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import body_landmarks  # noqa: E402
import safetensors_io  # noqa: E402
from metrics import accel_error, mpjpe, pa_mpjpe  # noqa: E402
from model import VIDEO_LANDMARKS, LandmarkVideoEncoder, landmark_features, load_exported, to_camera  # noqa: E402
from smpl import axis_angle_to_matrix, rot6d_to_matrix  # noqa: E402
from train_prior import (MIRROR, MIRROR_X, Body, augmented_window, cosine_schedule, data_terms, load_dataset,  # noqa: E402
                         mirror_rotations, mirrored_motion, rot6d, start_logs)
from synth_views import camera_from_world, normalized  # noqa: E402
from train_video import (decode_and_project, decoded_joints_loss, export_lifter, load_generator, project,  # noqa: E402
                         prior_encoder, round_to_half, teacher_targets)

BP_SMPL = list(body_landmarks.TO_SMPL.keys())
SMPL_BP = list(body_landmarks.TO_SMPL.values())


def nearest_found(found):
    """Each frame's source frame: itself when BlazePose found a pose, else the nearest that did (the earlier on
    a tie), as capture_pipeline.cpp fills; None when no frame has one."""
    idx = np.flatnonzero(found > 0.5)
    if idx.size == 0:
        return None
    t = np.arange(found.shape[0])
    pos = np.clip(np.searchsorted(idx, t), 0, idx.size - 1)
    before = idx[np.clip(pos - 1, 0, idx.size - 1)]
    after = idx[pos]
    return np.where(np.abs(t - before) <= np.abs(after - t), before, after)


def pinhole_image(X, hips0, distance):
    """Camera-frame points [..., T, K, 3] (with translation) -> image points (any unit; the box removes scale): a
    pinhole `distance` [...] in front of the first frame's hips hips0 [..., 1, 1, 3], or where the distance is 0
    orthographic (x and y as they are)."""
    zero = torch.zeros_like(distance)
    Xp = X - hips0 + torch.stack([zero, zero, distance], -1)[..., None, None, :]
    return torch.where((distance > 0)[..., None, None, None], Xp[..., :2] / Xp[..., 2:3].clamp(min=0.3), X[..., :2])


def geometric_features(points_3d, trans, distance):
    """Camera-frame points [..., T, 33, 3] posed without translation, the translation [..., T, 3], the pinhole's
    distance to the first frame's hips [...] (0: orthographic) -> the image points, the world points
    hips-centred, and the first frame's hips (where the pinhole aims)."""
    X = points_3d + trans[..., None, :]
    hips0 = (X[..., :1, 23:24, :] + X[..., :1, 24:25, :]) / 2
    return pinhole_image(X, hips0, distance), body_landmarks.hips_centred(points_3d), hips0


# BlazePose's 33 points with their mirror images (left <-> right), for a view mirrored in x.
BP_MIRROR = [0, 4, 5, 6, 1, 2, 3, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17, 20, 19, 22, 21, 24, 23, 26, 25, 28, 27,
             30, 29, 32, 31]


def mirrored_features(f):
    """Landmark features [..., 33*6] of a view mirrored in x: left and right swapped, the box's u and the world
    point's x negated (the box of mirrored points is the mirrored box, so u -> -u exactly)."""
    g = f.reshape(*f.shape[:-1], 33, 6)[..., BP_MIRROR, :].clone()
    g[..., 0], g[..., 2] = -g[..., 0], -g[..., 2]
    return g.flatten(-2)


def without_world(f):
    """Landmark features [..., 33*6] with the world points (wx, wy, wz) zeroed."""
    g = f.reshape(*f.shape[:-1], 33, 6).clone()
    g[..., 2:5] = 0
    return g.flatten(-2)


def mirrored_camera(yaw, pitch, roll):
    """The camera that sees the world mirrored in x (x -> -x) as C(yaw, pitch, roll) sees it, mirrored in the
    camera's x: diag(-1, 1, 1) C = C(-yaw, pitch, -roll) diag(-1, 1, 1), since the reflection turns rotations
    about y and z backwards and keeps those about x (C = diag(1, -1, -1) Rz Rx Ry)."""
    return -yaw, pitch, -roll


def self_check():
    """The mirror of a view is a view: diag(-1, 1, 1) C = C' diag(-1, 1, 1) with C' = mirrored_camera's camera,
    BP_MIRROR swaps left and right (an involution fixing only the nose), and mirroring features twice gives
    them back. Raises AssertionError otherwise."""
    M = MIRROR_X
    for yaw, pitch, roll in ((0, 0, 0), (130, 25, -7), (-75, -15, 12), (200, 35, 3)):
        assert torch.allclose(M @ camera_from_world(yaw, pitch, roll),
                              camera_from_world(*mirrored_camera(yaw, pitch, roll)) @ M, atol=1e-6)
    assert sorted(BP_MIRROR) == list(range(33)) and all(BP_MIRROR[BP_MIRROR[i]] == i for i in range(33))
    assert [i for i in range(33) if BP_MIRROR[i] == i] == [0]
    assert all(BP_MIRROR[a] == b for a, b in ((11, 12), (23, 24), (27, 28), (31, 32), (1, 4), (9, 10)))
    f = torch.randn(4, 33 * 6, generator=torch.Generator().manual_seed(5))
    assert torch.equal(mirrored_features(mirrored_features(f)), f)
    print("train_landmarks.self_check: a view's mirror is a view of the mirrored world from the mirrored camera")


def load_rendered(folders, body, encoder, limit=0, mirror=False):
    """Rendered views with BlazePose's outputs, from one folder or several: a dict of stacked tensors (features
    [N, T, 198] from BlazePose, their boxes, the geometric features of the same views, the 2-D labels in the box,
    the true joints, the teacher's mu and rotation, the truth for scoring). With `mirror` every view also comes
    mirrored in x (BlazePose's outputs, the labels and the motion), as a second view: training data that
    BlazePose's errors on real renders carry over to, at no rendering cost."""
    folders = [folders] if isinstance(folders, str) else folders
    files = sorted(f for folder in folders for f in glob.glob(os.path.join(folder, "*.npz")))[: limit or None]
    if not files:
        sys.exit(f"train_landmarks: no .npz views in {', '.join(folders)}")
    keep, views, dropped = [], [], 0
    for f in files:
        d = np.load(f)
        if "landmarks" not in d.files:
            sys.exit(f"train_landmarks: {f} has no BlazePose outputs (vmp synth --landmarks)")
        src = nearest_found(d["found"])
        if src is None:
            dropped += 1
            continue
        keep.append((f, d, src))
    out = {k: [] for k in ("f_bp", "f_geo", "j2d", "j2d_px", "center", "side", "size", "X", "bp_world", "found")}
    for f, d, src in keep:
        T = d["poses"].shape[0]
        S = d["images"].shape[1]
        R = axis_angle_to_matrix(torch.tensor(d["poses"], dtype=torch.float32).reshape(T, 24, 3))
        tr = torch.tensor(d["trans"], dtype=torch.float32)
        betas = torch.tensor(d["betas"], dtype=torch.float32)[:10]
        target = torch.cat([tr - tr[0], rot6d(R).reshape(T, 144), betas.expand(T, 10)], 1)
        camera = camera_from_world(*(float(d[k]) for k in ("yaw_deg", "pitch_deg", "roll_deg")))
        j2d = torch.tensor(d["joints_2d"], dtype=torch.float32)
        views.append((None, target, j2d, torch.ones(T, 24), camera))
        lm = torch.tensor(d["landmarks"], dtype=torch.float32)[src]
        world = torch.tensor(d["world"], dtype=torch.float32)[src]
        f_bp, (c, side) = landmark_features(lm[..., :2], world, lm[..., 3])
        # The same view's geometric features: the points on the body, projected with the view's own camera
        # (its weak-perspective label; a pinhole view's depth differences are left out).
        with torch.no_grad():
            P = body_landmarks.landmarks_3d(body, R, betas.expand(T, 10))
            joints, _ = body.forward(R, betas.expand(T, 10), torch.zeros(T, 3))
        cam = torch.tensor(d["cam"], dtype=torch.float32)
        img = (cam[:, None, :1] * (P[..., :2] + cam[:, None, 1:]) + 1) / 2 * S
        f_geo, _ = landmark_features(img, body_landmarks.hips_centred(P), torch.ones(T, 33))
        j_px = (j2d + 1) / 2 * S
        out["f_bp"].append(f_bp), out["f_geo"].append(f_geo), out["center"].append(c), out["side"].append(side)
        out["j2d"].append((j_px - c[:, None]) / side[:, None, None] * 2), out["j2d_px"].append(j_px)
        out["size"].append(S), out["X"].append(joints), out["bp_world"].append(world)
        out["found"].append(torch.tensor(d["found"] > 0.5))
        if mirror:
            yaw, pitch, roll = mirrored_camera(*(float(d[k]) for k in ("yaw_deg", "pitch_deg", "roll_deg")))
            Rm = mirror_rotations(R)
            target_m = torch.cat([(tr - tr[0]) @ MIRROR_X, rot6d(Rm).reshape(T, 144), betas.expand(T, 10)], 1)
            flip = torch.tensor([-1.0, 1.0])
            j2d_m = j2d[:, MIRROR] * flip
            views.append((None, target_m, j2d_m, torch.ones(T, 24), camera_from_world(yaw, pitch, roll)))
            out["f_bp"].append(mirrored_features(f_bp)), out["f_geo"].append(mirrored_features(f_geo))
            out["center"].append(torch.stack([S - c[:, 0], c[:, 1]], -1)), out["side"].append(side)
            out["j2d"].append(out["j2d"][-1][:, MIRROR] * flip), out["j2d_px"].append((j2d_m + 1) / 2 * S)
            out["size"].append(S), out["X"].append(joints[:, MIRROR] @ MIRROR_X)
            out["bp_world"].append(world[:, BP_MIRROR] @ MIRROR_X), out["found"].append(out["found"][-1])
    r = {k: torch.stack(v) if k != "size" else torch.tensor(v) for k, v in out.items()}
    r["mu"], r["R"] = teacher_targets(views, encoder)
    r["files"] = [k[0] for k in keep for _ in range(2 if mirror else 1)]
    r["dropped"] = dropped
    return r


def random_cameras(n, rng):
    """`vmp synth`'s camera ranges (vmp/capture/scene_random.cpp random_camera): [n, 3, 3] and distances [n]."""
    C, D = [], []
    for _ in range(n):
        C.append(camera_from_world(rng.uniform(0, 360), rng.uniform(-15, 35), max(-12, min(12, rng.gauss(0, 5)))))
        D.append(0.0 if rng.random() < 0.25 else rng.uniform(2.5, 10))
    return torch.stack(C), torch.tensor(D)


def geometric_batch(clips, cumulative, T, n, rng, body, encoder, rendered, noise):
    """n geometric views: (features [n, T, 198], teacher mu, rotation, 2-D labels in the box, true joints); each with
    a rendered view's residual track added, or none where `rendered` is None."""
    windows = torch.stack([augmented_window(clips, T, rng, cumulative) for _ in range(n)])
    with torch.no_grad():
        mu = encoder(windows, torch.ones(n, T, dtype=torch.bool))[0]
    C, D = random_cameras(n, rng)
    betas = torch.randn(n, 10).clamp(-2.5, 2.5)
    R = rot6d_to_matrix(windows[..., 3:147].reshape(n, T, 24, 6))
    R = torch.cat([C[:, None, None] @ R[:, :, :1], R[:, :, 1:]], 2)
    trans = (C[:, None] @ windows[..., :3, None])[..., 0]
    flat_b = betas[:, None].expand(n, T, 10).reshape(n * T, 10)
    with torch.no_grad():
        P = body_landmarks.landmarks_3d(body, R.flatten(0, 1), flat_b).reshape(n, T, 33, 3)
        joints, _ = body.forward(R.flatten(0, 1), flat_b, torch.zeros(n * T, 3))
    joints = joints.reshape(n, T, 24, 3)
    img, world, hips0 = geometric_features(P, trans, D)
    j_img = pinhole_image(joints + trans[..., None, :], hips0, D)
    f, (c, side) = landmark_features(img, world, torch.ones(n, T, 33))
    j2d = (j_img - c[..., None, :]) / side[..., None, None] * 2
    if rendered is not None:  # None: clean views (train_landmarks --clean)
        donor = torch.randint(0, rendered["f_bp"].shape[0], (n,))
        f = f + (rendered["f_bp"][donor] - rendered["f_geo"][donor])
    f = f + torch.randn_like(f) * noise
    return f, mu, C, j2d, joints


def held_out_arguments(description):
    """The command line of the scripts that score a lifter on held-out views (lifter_diagnosis.py, rescore_lifter.py)."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--holdout", required=True, help="held-out views from `vmp synth --landmarks`")
    ap.add_argument("--model", required=True, help="a landmark capture model folder (video_encoder.safetensors)")
    ap.add_argument("--prior", required=True, help="model folder with motion_encoder and motion_generator")
    ap.add_argument("--body", required=True)
    ap.add_argument("--threads", type=int, default=2)
    return ap


def lifter_and_generator(model, generator_folder):
    """The lifter of a landmark capture model folder (eval mode) and the frozen generator of `generator_folder`."""
    gen, gen_cfg, _ = load_generator(generator_folder)
    enc = LandmarkVideoEncoder(dict(VIDEO_LANDMARKS, d_model=gen_cfg["d_model"]))
    load_exported(enc, os.path.join(model, "video_encoder.safetensors"))
    return enc.eval(), gen


def window_in_camera(enc, gen, features, valid, mirror_average=False, refine=None):
    """What `vmp capture` makes of windows of landmark features [B, T, 33*6] (vmp::capture_detail::capture_window):
    the camera-frame motion [B, T, 157] (the latent decoded and turned into the camera) and the weak-perspective
    camera [B, T, 3]. With mirror_average (the engine's default) the windows' mirror images go through too, and
    both are the mean of the two, the mirrored ones mirrored back (the camera's cx negated), for each window whose
    two clip rotations are within 90 degrees of each other (vmp::capture_detail::mirror_agrees); the others keep
    their own pass. `refine` (an experiment, not in the engine: fit_landmarks.py) maps (features, mu, cam,
    orient) to a refined (mu, cam, orient) for each pass before it is decoded."""
    def lifted(f):
        mu, _, cam, _, orient = enc(f, valid)
        return refine(f, mu, cam, orient) if refine else (mu, cam, orient)

    mu, cam, orient = lifted(features)
    motion, cam = to_camera(gen(mu, valid)[0], orient, valid), cam.reshape(*valid.shape, 3)
    if mirror_average:
        mu_m, cam_m, orient_m = lifted(mirrored_features(features))
        back = MIRROR_X @ rot6d_to_matrix(orient_m) @ MIRROR_X
        cosine = ((rot6d_to_matrix(orient).transpose(-1, -2) @ back).diagonal(dim1=-2, dim2=-1).sum(-1) - 1) / 2
        share = (cosine > 0).to(motion.dtype)[:, None, None] / 2  # the mirrored pass's share of each window
        motion = (1 - share) * motion + share * mirrored_motion(to_camera(gen(mu_m, valid)[0], orient_m, valid))
        cam = (1 - share) * cam + share * cam_m.reshape(*valid.shape, 3) * torch.tensor([1.0, -1.0, 1.0])
    return motion, cam


def captured(enc, gen, body, features, valid, mirror_average=False, refine=None):
    """window_in_camera's motion posed and projected with its camera: project's (2-D [B, T, 24, 2], joints)."""
    return project(body, *window_in_camera(enc, gen, features, valid, mirror_average, refine))


def evaluate(enc, gen, body, held, mirror_average=False, refine=None, batch=1):
    """Held-out means over the views: the capture's MPJPE (pelvis-aligned), PA-MPJPE, 2-D (crop px), acceleration
    error (mm / frame^2), all 24 joints; then on the 12 points BlazePose shares with SMPL (hips-centred): the
    capture's MPJPE, PA-MPJPE, acceleration error, and BlazePose's world points' own. `batch` views go through
    together (each window on its own, as capture runs them)."""
    enc.eval()
    n = held["f_bp"].shape[0]
    T = held["f_bp"].shape[1]
    sums = np.zeros(10)
    with torch.no_grad():
        out = []
        for i0 in range(0, n, batch):
            valid = torch.ones(min(batch, n - i0), T, dtype=torch.bool)
            out += list(zip(*captured(enc, gen, body, held["f_bp"][i0:i0 + batch], valid, mirror_average, refine)))
        for i in range(n):
            x2d, j = out[i]
            jt = held["X"][i]
            px = x2d * held["side"][i][:, None, None] / 2 + held["center"][i][:, None]
            hips = lambda x: x - (x[:, 1:2] + x[:, 2:3]) / 2  # noqa: E731
            sub, sub_t = hips(j)[:, SMPL_BP], hips(jt)[:, SMPL_BP]
            bp = held["bp_world"][i][:, BP_SMPL]
            sums += np.array([
                mpjpe(j, jt).item() * 1000, pa_mpjpe(j.double(), jt.double()).item() * 1000,
                (px - held["j2d_px"][i]).norm(dim=-1).mean().item(), accel_error(j - j[:, :1], jt - jt[:, :1]).item() * 1000,
                (sub - sub_t).norm(dim=-1).mean().item() * 1000, pa_mpjpe(sub.double(), sub_t.double()).item() * 1000,
                accel_error(sub, sub_t).item() * 1000,
                (bp - sub_t).norm(dim=-1).mean().item() * 1000, pa_mpjpe(bp.double(), sub_t.double()).item() * 1000,
                accel_error(bp, sub_t).item() * 1000])
    enc.train()
    return sums / n


def prior_floor(gen, body, held):
    """What the prior itself gives on the held-out views, the floor of any lifter trained to its latent: the
    teacher's mu (the prior's motion encoder on the true motion) and the true clip rotation through the generator;
    MPJPE (pelvis-aligned), PA-MPJPE and acceleration error as evaluate's."""
    T = held["f_bp"].shape[1]
    valid = torch.ones(1, T, dtype=torch.bool)
    sums = np.zeros(3)
    with torch.no_grad():
        for i in range(held["f_bp"].shape[0]):
            orient = held["R"][i:i + 1, :2, :].reshape(1, 6)  # the first two rows: model.py's 6D
            _, j = decode_and_project(gen, body, held["mu"][i:i + 1], orient, valid, torch.ones(1, T, 3))
            j, jt = j[0], held["X"][i]
            sums += np.array([mpjpe(j, jt).item() * 1000, pa_mpjpe(j.double(), jt.double()).item() * 1000,
                              accel_error(j - j[:, :1], jt - jt[:, :1]).item() * 1000])
    return sums / held["f_bp"].shape[0]


EVAL_NAMES = ["mpjpe_mm", "pa_mpjpe_mm", "2d_px", "accel_mm", "mpjpe12_mm", "pa_mpjpe12_mm", "accel12_mm",
              "blazepose_mpjpe12_mm", "blazepose_pa_mpjpe12_mm", "blazepose_accel12_mm"]


def hrnet_row(folder, held, body):
    """The HRNet image capture model of `folder` (vmp/data/capture_hrnet) on the same held-out views: their crops
    shrunk to its input size (area average), z = mu through its own generator; MPJPE, PA-MPJPE, 2-D (crop px of
    the rendered size) and acceleration error, all 24 joints, as evaluate's first four."""
    from model import video_encoder
    path = os.path.join(folder, "video_encoder.safetensors")
    tensors, meta = safetensors_io.load(path)
    cfg = json.loads(meta["config"])
    enc = video_encoder(cfg).eval()
    load_exported(enc, path)
    gen = load_generator(folder)[0]
    S = cfg["image"]
    sums = np.zeros(4)
    with torch.no_grad():
        for i, f in enumerate(held["files"]):
            img = torch.tensor(np.load(f)["images"][..., ::-1].copy()).permute(0, 3, 1, 2).float()
            size = img.shape[-1]
            img = torch.nn.functional.interpolate(img, size=(S, S), mode="area").round()
            T = img.shape[0]
            valid = torch.ones(1, T, dtype=torch.bool)
            mu, _, cam, _, orient = enc(normalized(img.to(torch.uint8))[None], valid)
            x2d, j = decode_and_project(gen, body, mu, orient, valid, cam)
            j, jt = j[0], held["X"][i]
            px = (x2d[0] + 1) / 2 * size
            sums += np.array([mpjpe(j, jt).item() * 1000, pa_mpjpe(j.double(), jt.double()).item() * 1000,
                              (px - held["j2d_px"][i]).norm(dim=-1).mean().item(),
                              accel_error(j - j[:, :1], jt - jt[:, :1]).item() * 1000])
    return sums / len(held["files"])


def report(step, e):
    print(f"step {step}: held-out MPJPE {e[0]:.1f} mm, PA-MPJPE {e[1]:.1f} mm, 2-D {e[2]:.2f} px, accel {e[3]:.1f}; "
          f"12 points: capture {e[4]:.1f} / PA {e[5]:.1f} / accel {e[6]:.1f}, BlazePose world {e[7]:.1f} / PA {e[8]:.1f} "
          f"/ accel {e[9]:.1f}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True, help="`vmp dataset` folder (its training split gives the geometric views)")
    ap.add_argument("--rendered", required=True, nargs="+",
                    help="folders of training views from `vmp synth --landmarks` (training takes)")
    ap.add_argument("--mirror", action="store_true",
                    help="also train on every rendered view mirrored in x (left and right swapped)")
    ap.add_argument("--holdout", required=True, help="held-out views from `vmp synth --landmarks` (validation takes)")
    ap.add_argument("--prior", required=True, help="model folder with motion_encoder and motion_generator")
    ap.add_argument("--body", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--batch", type=int, default=64, help="clips a step, half rendered and half geometric")
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--warmup", type=int, default=150)
    ap.add_argument("--noise", type=float, default=0.005, help="Gaussian noise on the geometric features, beyond the residuals")
    ap.add_argument("--clean", action="store_true",
                    help="a diagnosis, not a capture model: every batch geometric, without BlazePose's residuals (what the "
                         "lifter can learn from perfect landmarks; lifter_diagnosis.py scores it on clean inputs)")
    ap.add_argument("--blocks", type=int, default=VIDEO_LANDMARKS["blocks"])
    ap.add_argument("--save-every", type=int, default=500)
    ap.add_argument("--joints-weight", type=float, default=0.0,
                    help="weight of a 3-D term: the pelvis-aligned joints (m^2) of mu decoded by the frozen generator, "
                         "turned by orient, against the true ones (train_lifter.py's): mu's errors weighed by what they "
                         "do to the pose")
    ap.add_argument("--init", help="start from this model folder's video_encoder.safetensors (a landmark lifter)")
    ap.add_argument("--no-world", action="store_true",
                    help="an experiment: BlazePose's world points left out of every view's features (zeros), so that the "
                         "lifter reads the image points and visibility alone")
    ap.add_argument("--half", action="store_true", help="export float16 (scored after rounding)")
    ap.add_argument("--hrnet", help="also score this HRNet capture model folder (vmp/data/capture_hrnet) on the held-out views")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = random.Random(args.seed)
    os.makedirs(args.out, exist_ok=True)

    gen, gen_cfg, gen_path = load_generator(args.prior)
    body = Body(args.body)
    encoder = prior_encoder(args.prior)
    train_clips, _, summary, _ = load_dataset(args.dataset)
    cfg = dict(VIDEO_LANDMARKS, blocks=args.blocks, d_model=gen_cfg["d_model"])
    enc = LandmarkVideoEncoder(cfg)
    if args.init:
        load_exported(enc, os.path.join(args.init, "video_encoder.safetensors"))
    t0 = time.time()
    rendered = load_rendered(args.rendered, body, encoder, mirror=args.mirror)
    held = load_rendered(args.holdout, body, encoder)
    if args.no_world:
        for views in (rendered, held):
            views["f_bp"], views["f_geo"] = without_world(views["f_bp"]), without_world(views["f_geo"])
    T = rendered["f_bp"].shape[1]
    if T > cfg["max_frames"]:
        sys.exit(f"train_landmarks: {T}-frame views, more than max_frames {cfg['max_frames']}")
    clips = [c for c in train_clips if c[0].shape[0] >= T]
    cumulative = None
    print(f"train_landmarks: {rendered['f_bp'].shape[0]} rendered training views ({rendered['dropped']} without a pose "
          f"left out), {held['f_bp'].shape[0]} held-out ({held['dropped']} left out), {len(clips)} training clips for "
          f"geometric views; loaded in {time.time() - t0:.0f} s")
    floor = prior_floor(gen, body, held)
    print(f"train_landmarks: the prior's own floor on the held-out views (its encoder's mu of the true motion, the true "
          f"rotation): MPJPE {floor[0]:.1f} mm, PA-MPJPE {floor[1]:.1f} mm, accel {floor[2]:.1f}", flush=True)
    residual = (rendered["f_bp"] - rendered["f_geo"]).reshape(-1, 33, 6)
    print("train_landmarks: BlazePose's residual on the rendered training views: image "
          f"{residual[..., :2].norm(dim=-1).mean():.4f} box units, world {residual[..., 2:5].norm(dim=-1).mean() * 1000:.1f} mm")

    opt = torch.optim.AdamW([p for p in enc.parameters() if p.requires_grad], lr=args.lr, weight_decay=1e-4)
    schedule = cosine_schedule(args.steps, True)
    start_logs(args.out, ",".join("heldout_" + n for n in EVAL_NAMES))
    losses_csv = open(os.path.join(args.out, "losses.csv"), "a")
    heldout_csv = open(os.path.join(args.out, "heldout.csv"), "a")
    nr = 0 if args.clean else args.batch // 2
    ng = args.batch - nr
    valid = torch.ones(args.batch, T, dtype=torch.bool)
    t0 = time.time()
    for step in range(1, args.steps + 1):
        for g in opt.param_groups:
            g["lr"] = args.lr * schedule(step) * min(1.0, step / max(1, args.warmup))
        idx = torch.randint(0, rendered["f_bp"].shape[0], (nr,))
        fg, mug, Rg, j2dg, Xg = geometric_batch(clips, cumulative, T, ng, rng, body, encoder, None if args.clean else rendered,
                                                args.noise)
        if args.no_world:
            fg = without_world(fg)
        f = torch.cat([rendered["f_bp"][idx], fg])
        mu_t = torch.cat([rendered["mu"][idx], mug])
        R_t = torch.cat([rendered["R"][idx], Rg])
        j2d = torch.cat([rendered["j2d"][idx], j2dg])
        X = torch.cat([rendered["X"][idx], Xg])
        mu, _, cam, _, orient = enc(f, valid)
        l_mu = ((mu - mu_t) ** 2).mean()
        l_rot = ((rot6d_to_matrix(orient) - R_t) ** 2).mean()
        c = cam.reshape(args.batch, T, 1, 3)
        x2d = c[..., :1] * (X[..., :2] + c[..., 1:])
        l2d = ((x2d - j2d) ** 2).mean() / 2
        loss = l_mu + l_rot + 100 * l2d
        if args.joints_weight:
            l_j = decoded_joints_loss(gen, body, mu, orient, cam, X, valid)
            loss = loss + args.joints_weight * l_j
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses_csv.write(f"{step},{loss.item():.6f},\n")
        if step % 100 == 0:
            print(f"step {step}/{args.steps} loss {loss.item():.4f} (mu {l_mu.item():.4f} rotation {l_rot.item():.4f} "
                  f"2D {l2d.item():.5f}{f' joints {l_j.item():.5f}' if args.joints_weight else ''}) "
                  f"{step / (time.time() - t0):.1f} steps/s", flush=True)
        if step % args.save_every == 0 or step == args.steps:
            e = evaluate(enc, gen, body, held)
            heldout_csv.write(f"{step}," + ",".join(f"{x:.3f}" for x in e) + "\n")
            heldout_csv.flush(), losses_csv.flush()
            report(step, e)

    if args.half:  # what the float16 file holds is what is scored
        round_to_half(enc)
    e = evaluate(enc, gen, body, held)
    report("final" + (" (float16)" if args.half else ""), e)
    e_mirror = evaluate(enc, gen, body, held, mirror_average=True)
    report("final, averaged with the mirror image (vmp capture's default)", e_mirror)
    hrnet = {}
    if args.hrnet:
        h = hrnet_row(args.hrnet, held, body)
        print(f"train_landmarks: the HRNet model {args.hrnet} on the same held-out views: MPJPE {h[0]:.1f} mm, "
              f"PA-MPJPE {h[1]:.1f} mm, 2-D {h[2]:.2f} px, accel {h[3]:.1f}", flush=True)
        hrnet = {"heldout_hrnet_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES[:4], h)}
    terms = data_terms(summary)
    meta = dict(cfg, trained={"stage": "II (landmark lifter)", "steps": args.steps, "batch": args.batch, "lr": args.lr,
                              "rendered_views": rendered["f_bp"].shape[0], "mirrored": args.mirror, "heldout_views": held["f_bp"].shape[0],
                              "dataset": args.dataset, "prior": args.prior, "landmark_model": "full",
                              "joints_weight": args.joints_weight, "init": args.init,
                              "float16": args.half, "data_terms": terms,
                              **{"heldout_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES, e)},
                              **{"heldout_mirror_average_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES[:7], e_mirror)},
                              **{"heldout_prior_floor_" + n: round(float(x), 3)
                                 for n, x in zip(("mpjpe_mm", "pa_mpjpe_mm", "accel_mm"), floor)}, **hrnet})
    export_lifter(enc, args.out, meta, args.half, gen_path)
    print(f"train_landmarks: wrote {args.out}/video_encoder.safetensors")


if __name__ == "__main__":
    main()
