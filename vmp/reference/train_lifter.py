#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Stage II for the keypoint-lifting video encoder (model.KeypointVideoEncoder, config kind "keypoints").

    /usr/bin/python3 vmp/reference/train_lifter.py VIEWS/ --holdout VIEWS_HELD_OUT/ \\
        --keypoints vmp/data/training/keypoints_w8 --prior vmp/data/training/prior_without_131_01 \\
        --body BODY.safetensors --out models/lifter --steps 3000

The backbone and heatmap head come from a stage 0 folder (train_keypoints.py: backbone.safetensors,
keypoint_head.safetensors) and stay frozen: every view's 2-D joints are computed once (soft_argmax of the
heatmaps) and cached in OUT/. The lifter (embedding, STE blocks, heads) then trains on them alone, which
costs milliseconds a clip where the image encoder's stage II cost seconds (docs/TRAINING.md, "Stage II so far"):
  - mu against the prior's own motion encoder on the clip's true motion (train_video.teacher_targets),
  - the clip rotation (orient, 6D) against the true one (mean squared error of the rotation matrices),
  - 100 L_2D for the camera head: the true joints (posed without translation) projected by cam_t against
    the labelled 2-D joints (train_video.stage_ii_loss's L_2D),
  - with --joints-weight, the pelvis-aligned 3-D joints of mu decoded by the frozen generator (turned by orient),
on the training clips' labelled 2-D joints with Gaussian noise of --noise-px (or, --train-on predicted, the net's
own keypoints; --train-on residuals, the labels plus another clip's keypoint errors); held-out clips are always
scored on the net's keypoints. logvar is not trained (capture decodes mu).
Held-out figures (every --save-every steps and at the end, all clips): the whole model of record on the
held-out views' cached keypoints, z = mu, through the prior's generator (train_video.evaluate's metrics),
beside the teacher's floor. OUT gets a model folder: video_encoder.safetensors (the whole encoder, its
config in the metadata), the prior's motion_generator.safetensors, losses.csv and heldout.csv.
"""
import argparse
import glob
import hashlib
import json
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from model import VIDEO_KEYPOINTS, KeypointVideoEncoder, load_exported  # noqa: E402
from smpl import rot6d_to_matrix  # noqa: E402
from train_keypoints import load_backbone  # noqa: E402
from train_prior import Body, cosine_schedule, rot6d, start_logs  # noqa: E402
from synth_views import load_views, normalized  # noqa: E402
from train_video import (clip_errors, decode_and_project, decoded_joints_loss, export_lifter, load_generator,  # noqa: E402
                         prior_encoder, project, round_to_half, teacher_targets)


TRAIN_ON = {"labels": "labelled 2-D joints", "predicted": "predicted keypoints",
            "residuals": "labelled 2-D joints plus other clips' keypoint errors"}


def load_labels(folder):
    """The clips' labels without their pictures (train_video.load_views without images), and the files; every
    clip must say its camera (the teacher needs it)."""
    views = load_views(folder, images=False)
    if any(v[4] is None for v in views):
        sys.exit(f"train_lifter: a clip in {folder} does not say its camera (yaw_deg, pitch_deg, roll_deg)")
    return views, sorted(glob.glob(os.path.join(folder, "*.npz")))


def cached_keypoints(enc, files, cache, image, weights):
    """soft_argmax joints [N, T, J, 2] of every clip's frames, computed once per (files, keypoint weights: the
    digest of the stage 0 files they came from)."""
    if os.path.exists(cache):
        c = torch.load(cache)
        if c["files"] == files and c.get("weights") == weights:
            return c["j2d"]
    out, t0 = [], time.time()
    with torch.no_grad():
        for i, f in enumerate(files):
            img = torch.tensor(np.load(f)["images"][..., ::-1].copy()).permute(0, 3, 1, 2).contiguous()
            if img.shape[-1] != image:
                img = torch.nn.functional.interpolate(img.float(), size=(image, image), mode="area").round().to(torch.uint8)
            out.append(enc.joints_2d(normalized(img)))
            if i % 250 == 0:
                print(f"train_lifter: keypoints of clip {i}/{len(files)} ({time.time() - t0:.0f} s)", flush=True)
    j2d = torch.stack(out)
    torch.save({"files": files, "weights": weights, "j2d": j2d}, cache + ".tmp")
    os.replace(cache + ".tmp", cache)
    return j2d


def true_joints(body, views):
    """Each clip's true joints posed without translation [N, T, 24, 3] (what cam_t projects)."""
    out = []
    with torch.no_grad():
        for v in views:
            T = v[1].shape[0]
            out.append(project(body, v[1][None], torch.zeros(1, T, 3))[1][0])
    return torch.stack(out)


def evaluate(enc, gen, body, views, j2d, rotations, teacher=None):
    """Mean held-out errors of the whole model with z = mu: 3-D pelvis-aligned and PA (mm), 2-D (crop px), the
    clip rotation's median error (degrees) against the true rotations [N, 3, 3]; with teacher, its mu and
    rotation instead (the floor)."""
    enc.eval()
    e3 = pa = e2 = 0.0
    angles = []
    with torch.no_grad():
        for i, (_, target, jt2, _, _) in enumerate(views):
            T = target.shape[0]
            valid = torch.ones(1, T, dtype=torch.bool)
            mu, _, cam, _, orient = enc.lift(j2d[i], valid)
            if teacher is not None:
                mu, orient = teacher[0][i:i + 1], rot6d(teacher[1][i:i + 1])
            x2d, j = decode_and_project(gen, body, mu, orient, valid, cam)
            errors = clip_errors(body, j, x2d, target, cam, jt2, enc.cfg["image"])
            e3, pa, e2 = e3 + errors[0], pa + errors[1], e2 + errors[2]
            c = ((rot6d_to_matrix(orient)[0].T @ rotations[i]).diagonal().sum().item() - 1) / 2
            angles.append(float(np.degrees(np.arccos(np.clip(c, -1, 1)))))
    enc.train()
    n = len(views)
    return e3 / n, pa / n, e2 / n, float(np.median(angles))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("views", help="folder of training clips (train_video.py's format, with their cameras)")
    ap.add_argument("--holdout", required=True, help="folder of held-out clips")
    ap.add_argument("--keypoints", required=True, help="stage 0 folder: backbone.safetensors, keypoint_head.safetensors")
    ap.add_argument("--prior", required=True, help="model folder with motion_encoder and motion_generator")
    ap.add_argument("--body", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--warmup", type=int, default=150, help="steps of linear learning-rate warm-up before the cosine")
    ap.add_argument("--noise-px", type=float, default=2.5, help="Gaussian noise on the training keypoints (crop px)")
    ap.add_argument("--train-on", choices=tuple(TRAIN_ON), default="labels",
                    help="the training clips' 2-D joints: the labels plus --noise-px (default); the stage 0 net's "
                         "predictions (their errors are the net's own, correlated over a clip); or residuals: each "
                         "clip's labels plus the net's error track (prediction - label) of another training clip, so "
                         "the errors keep their per-joint bias and time correlation on every pose")
    ap.add_argument("--joints-weight", type=float, default=0.0,
                    help="weight of a 3-D term: the pelvis-aligned joints (m^2) of mu decoded by the frozen generator, "
                         "turned by orient, against the true ones; it weighs mu's errors by what they do to the pose")
    ap.add_argument("--blocks", type=int, default=VIDEO_KEYPOINTS["blocks"])
    ap.add_argument("--save-every", type=int, default=500)
    ap.add_argument("--half", action="store_true", help="export float16 (scored after rounding)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    os.makedirs(args.out, exist_ok=True)

    gen, gen_cfg, gen_path = load_generator(args.prior)
    body = Body(args.body)
    kp_cfg = json.loads(safetensors_io.load(os.path.join(args.keypoints, "backbone.safetensors"))[1]["config"])
    cfg = dict(VIDEO_KEYPOINTS, width=kp_cfg["width"], image=kp_cfg["image"], blocks=args.blocks,
               head=[kp_cfg["width"] * k for k in (1, 2, 4, 8)], d_model=gen_cfg["d_model"])
    enc = KeypointVideoEncoder(cfg)
    load_backbone(enc.backbone, os.path.join(args.keypoints, "backbone.safetensors"))
    load_exported(enc.keypoints, os.path.join(args.keypoints, "keypoint_head.safetensors"))
    enc.backbone.eval(), enc.keypoints.eval()
    for p in list(enc.backbone.parameters()) + list(enc.keypoints.parameters()):
        p.requires_grad_(False)

    train, train_files = load_labels(args.views)
    held, held_files = load_labels(args.holdout)
    T = train[0][1].shape[0]
    if T > cfg["max_frames"]:
        sys.exit(f"train_lifter: {T}-frame clips, more than max_frames {cfg['max_frames']}")
    weights = hashlib.sha256(b"".join(open(os.path.join(args.keypoints, n), "rb").read()
                                      for n in ("backbone.safetensors", "keypoint_head.safetensors"))).hexdigest()
    # The training clips' own keypoints only when the lifter trains on them (computing them costs minutes).
    j_train = cached_keypoints(enc, train_files, os.path.join(args.out, "keypoints_train.pt"), cfg["image"], weights) \
        if args.train_on != "labels" else None
    j_held = cached_keypoints(enc, held_files, os.path.join(args.out, "keypoints_heldout.pt"), cfg["image"], weights)
    size = cfg["image"]
    print(f"train_lifter: {len(train)} training clips of {T} frames, trained on their "
          f"{TRAIN_ON[args.train_on]}")
    for name, views, j in (("training", train, j_train), ("held-out", held, j_held)):
        if j is not None:
            err = ((j - torch.stack([v[2] for v in views])).norm(dim=-1) * size / 2).mean().item()
            print(f"train_lifter: the {name} clips' predicted keypoints are {err:.2f} px from the labels")
    encoder = prior_encoder(args.prior)
    mu_t, R_t = teacher_targets(train, encoder)
    teacher_held = teacher_targets(held, encoder)
    X_t = true_joints(body, train)
    j2d_t = torch.stack([v[2] for v in train])
    conf_t = torch.stack([v[3] for v in train])
    floor = evaluate(enc, gen, body, held, j_held, teacher_held[1], teacher_held)
    print(f"train_lifter: the teacher's own held-out errors: MPJPE {floor[0]:.1f} mm, PA-MPJPE {floor[1]:.1f} mm")

    trained = [p for p in enc.parameters() if p.requires_grad]
    opt = torch.optim.AdamW(trained, lr=args.lr, weight_decay=1e-4)
    schedule = cosine_schedule(args.steps, True)
    start_logs(args.out, "heldout_mpjpe_mm,heldout_pa_mpjpe_mm,heldout_2d_px,heldout_rotation_deg")
    losses_csv = open(os.path.join(args.out, "losses.csv"), "a")
    heldout_csv = open(os.path.join(args.out, "heldout.csv"), "a")
    valid = torch.ones(args.batch, T, dtype=torch.bool)
    px = 2.0 / size
    t0 = time.time()
    for step in range(1, args.steps + 1):
        for g in opt.param_groups:
            g["lr"] = args.lr * schedule(step) * min(1.0, step / max(1, args.warmup))
        idx = torch.randint(0, len(train), (args.batch,))
        if args.train_on == "labels":
            j = j2d_t[idx]
        elif args.train_on == "predicted":
            j = j_train[idx]
        else:
            donor = torch.randint(0, len(train), (args.batch,))
            j = j2d_t[idx] + (j_train[donor] - j2d_t[donor])
        j = j + torch.randn(args.batch, T, 24, 2) * args.noise_px * px
        mu, _, cam, _, orient = enc.lift(j.flatten(0, 1), valid)
        l_mu = ((mu - mu_t[idx]) ** 2).mean()
        l_rot = ((rot6d_to_matrix(orient) - R_t[idx]) ** 2).mean()
        c = cam.reshape(args.batch, T, 1, 3)
        x2d = c[..., :1] * (X_t[idx][..., :2] + c[..., 1:])
        mask = (conf_t[idx] > 0.5).float()[..., None]
        l2d = (((x2d - j2d_t[idx]) ** 2) * mask).sum() / mask.sum().clamp(min=1) / 2
        loss = l_mu + l_rot + 100 * l2d
        if args.joints_weight:
            l_j = decoded_joints_loss(gen, body, mu, orient, cam, X_t[idx], valid)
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
            e3, pa, e2, ang = evaluate(enc, gen, body, held, j_held, teacher_held[1])
            heldout_csv.write(f"{step},{e3:.2f},{pa:.2f},{e2:.3f},{ang:.2f}\n")
            heldout_csv.flush(), losses_csv.flush()
            print(f"step {step}: {len(held)} held-out clips: MPJPE {e3:.1f} mm, PA-MPJPE {pa:.1f} mm, 2-D {e2:.2f} px, "
                  f"rotation {ang:.1f} deg (median)", flush=True)

    if args.half:  # what the float16 file holds is what is scored
        round_to_half(enc)
        e3, pa, e2, ang = evaluate(enc, gen, body, held, j_held, teacher_held[1])
        print(f"train_lifter: float16 weights: MPJPE {e3:.1f} mm, PA-MPJPE {pa:.1f} mm, 2-D {e2:.2f} px, rotation {ang:.1f} deg")
    meta = dict(cfg, trained={"steps": args.steps, "views": args.views, "keypoints": args.keypoints, "prior": args.prior,
                              "noise_px": args.noise_px, "train_on": args.train_on,
                              "joints_weight": args.joints_weight})
    export_lifter(enc, args.out, meta, args.half, gen_path)
    print(f"train_lifter: wrote {args.out}/video_encoder.safetensors")


if __name__ == "__main__":
    main()
