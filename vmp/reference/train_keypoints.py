#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Stage 0 (beyond the paper): trains the video encoder's HRNet backbone alone on 2-D keypoint heatmaps.

    /usr/bin/python3 vmp/reference/train_keypoints.py VIEWS/ --holdout VIEWS_HELD_OUT/ --out models/keypoints \\
        --width 8 --image 64 --steps 20000

The paper starts stage II from an ImageNet-pretrained HRNet-W32. Trained from scratch inside stage II the
backbone learns no pose on this machine's budget: its only signal passes through one latent per clip and
the frozen generator, and a clip's frames are one body, one camera, one background (docs/TRAINING.md, "Stage II so
far"). Here every sample is one frame drawn from any clip (so a batch of 32 is 32 views), mirrored half of
the time (the joints' sides swapped), and supervised per pixel: one Gaussian per SMPL joint (one cell wide)
on the 1/4-resolution branch of stage 4 (HRNet's own pose task), mean squared error x1000. The views are
train_video.py's format (what `vmp synth` writes). `train_video.py --backbone OUT` then starts stage II
from OUT/backbone.safetensors.

OUT/backbone.safetensors (the HRNet state_dict, config in its metadata), OUT/keypoint_head.safetensors,
OUT/checkpoint_keypoints.pt (--resume), OUT/losses.csv and OUT/heldout.csv (2-D error in crop pixels of the
heatmap peak, every --save-every steps, for `vmp plot`).
"""
import argparse
import json
import os
import random
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import hrnet  # noqa: E402
import safetensors_io  # noqa: E402
from model import KeypointHead, export, load_exported  # noqa: E402
from synth_views import load_views, normalized  # noqa: E402
from train_prior import cosine_schedule, save_checkpoint, start_logs  # noqa: E402

# SMPL's 24 joints with their mirror images (left <-> right), for a horizontally flipped crop.
MIRROR = [0, 2, 1, 3, 5, 4, 6, 8, 7, 9, 11, 10, 12, 14, 13, 15, 17, 16, 19, 18, 21, 20, 23, 22]


def heatmap_targets(j2d, H, W):
    """One unit Gaussian per joint, one cell wide, at j2d [N, J, 2] (crop coordinates in [-1, 1]): [N, J, H, W]."""
    u = ((j2d[..., 0] + 1) * W / 2 - 0.5)[..., None, None]
    v = ((j2d[..., 1] + 1) * H / 2 - 0.5)[..., None, None]
    xs = torch.arange(W, dtype=torch.float32).view(1, 1, 1, W)
    ys = torch.arange(H, dtype=torch.float32).view(1, 1, H, 1)
    return torch.exp(-((xs - u) ** 2 + (ys - v) ** 2) / 2)


def heatmap_loss(maps, j2d, conf):
    """Mean squared error against heatmap_targets, x1000 (all-zero maps score about 12); joints with conf <= 0.5
    do not count."""
    mask = (conf > 0.5).float()[..., None, None]
    return 1000 * (((maps - heatmap_targets(j2d, maps.shape[2], maps.shape[3])) ** 2) * mask).mean()


def heatmap_joints(maps):
    """Each map's peak, moved a quarter cell towards its higher neighbour (the usual sub-cell refinement; not at the
    border), in crop coordinates [-1, 1]: [N, J, 2]."""
    N, J, H, W = maps.shape
    flat = maps.flatten(2)
    idx = flat.argmax(-1)
    x, y = (idx % W).float(), (idx // W).float()

    def neighbour(dx, dy):
        xi = (x + dx).clamp(0, W - 1).long()
        yi = (y + dy).clamp(0, H - 1).long()
        return flat.gather(-1, (yi * W + xi)[..., None])[..., 0]

    # Only between two neighbours: at the border the missing one would be the peak itself, pushing it outwards.
    x = x + 0.25 * torch.sign(neighbour(1, 0) - neighbour(-1, 0)) * ((x > 0) & (x < W - 1))
    y = y + 0.25 * torch.sign(neighbour(0, 1) - neighbour(0, -1)) * ((y > 0) & (y < H - 1))
    return torch.stack([(x + 0.5) / W * 2 - 1, (y + 0.5) / H * 2 - 1], -1)


class KeypointNet(torch.nn.Module):
    """HRNet (the video encoder's config) and the keypoint head on its stage-4 branches."""

    def __init__(self, width, joints=24):
        super().__init__()
        self.backbone = hrnet.HRNet(width=width, head=(width, 2 * width, 4 * width, 8 * width))
        self.head = KeypointHead(width, joints)

    def forward(self, images):
        return self.head(self.backbone.branches(images))


def self_check():
    """The heatmap geometry: each map's peak refined lands within a quarter cell (plus the refinement's own
    quarter) of the joint it was drawn at, and a mirrored crop's targets are the mirrored targets. Raises on a
    failure; tests/training_smoke.cmake runs it."""
    g = torch.Generator().manual_seed(3)
    for H, W in ((16, 16), (7, 13)):
        j = torch.rand(5, 24, 2, generator=g) * 1.8 - 0.9
        got = heatmap_joints(heatmap_targets(j, H, W))
        err = ((got - j) * torch.tensor([W / 2.0, H / 2.0])).abs().max().item()  # in cells
        assert err <= 0.5 + 1e-4, f"heatmap peak {err:.3f} cells from its joint ({H}x{W})"
        mirrored = heatmap_targets(j * torch.tensor([-1.0, 1.0]), H, W)
        assert torch.allclose(mirrored, heatmap_targets(j, H, W).flip(-1), atol=1e-5), "a mirrored crop's heatmaps"
    assert [MIRROR[MIRROR[i]] for i in range(24)] == list(range(24)) and MIRROR[1] == 2 and MIRROR[0] == 0
    print("train_keypoints self-check: ok")


# The classification head's modules: no keypoint loss reaches them, so they are left out of backbone.safetensors.
UNTRAINED = ("incre_modules.", "downsamp_modules.")


def export_backbone(backbone, path, config):
    """What stage 0 trains of the backbone (all but UNTRAINED), as float16: half the size in the repository, and
    a starting point for further training, which runs in float32."""
    tensors = {k: v.half() for k, v in backbone.state_dict().items()
               if not k.startswith(UNTRAINED) and not k.endswith("num_batches_tracked")}
    safetensors_io.save(path, tensors, {"config": json.dumps(config)})


def load_backbone(backbone, path):
    """export_backbone's file into an HRNet of the same width (the classification head's modules keep their
    weights); its config."""
    tensors, meta = safetensors_io.load(path)
    missing, unexpected = backbone.load_state_dict({k: torch.tensor(np.array(v), dtype=torch.float32)
                                                    for k, v in tensors.items()}, strict=False)
    missing = [k for k in missing if not k.startswith(UNTRAINED) and not k.endswith("num_batches_tracked")]
    if missing or unexpected:
        sys.exit(f"{path}: not a backbone of this HRNet (missing {missing[:3]}, unexpected {unexpected[:3]})")
    return json.loads(meta["config"])


def frames_of(views):
    """Every (clip, frame) pair of the views: the samples."""
    return [(c, t) for c, v in enumerate(views) for t in range(v[0].shape[0])]


def batch_of(views, picks, rng=None):
    """Normalised images [N, 3, S, S], 2-D joints and confidences of the picked frames; with rng, each mirrored
    with probability 1/2 (image columns reversed, x negated, left and right swapped)."""
    imgs, joints, confs = [], [], []
    for c, t in picks:
        img, _, j2d, conf, _ = views[c]
        im, j, cf = img[t], j2d[t].clone(), conf[t]
        if rng is not None and rng.random() < 0.5:
            im, j, cf = im.flip(-1), j[MIRROR] * torch.tensor([-1.0, 1.0]), cf[MIRROR]
        imgs.append(im), joints.append(j), confs.append(cf)
    return normalized(torch.stack(imgs)), torch.stack(joints), torch.stack(confs)


def evaluate(net, views, chunk=64):
    """Mean 2-D error (crop pixels) of the heatmap peaks and the mean loss, over every frame of the views."""
    net.eval()
    err = loss = n = 0.0
    samples = frames_of(views)
    with torch.no_grad():
        for i in range(0, len(samples), chunk):
            img, j2d, conf = batch_of(views, samples[i:i + chunk])
            maps = net(img)
            size = img.shape[-1]
            err += ((heatmap_joints(maps) - j2d).norm(dim=-1) * size / 2).mean(-1).sum().item()
            loss += heatmap_loss(maps, j2d, conf).item() * img.shape[0]
            n += img.shape[0]
    net.train()
    return err / n, loss / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("views", help="folder of training clips (train_video.py's format)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--holdout", help="folder of held-out clips to report the 2-D error on")
    ap.add_argument("--width", type=int, default=8, help="HRNet width (as train_video.py --width)")
    ap.add_argument("--image", type=int, default=0, help="train at this crop size, shrinking larger crops (0: as stored)")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--batch", type=int, default=32, help="frames per step, each from a clip drawn at random")
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--cosine", action="store_true", help="decay the learning rate to 0 over --steps (cosine)")
    ap.add_argument("--init", help="start from this folder's backbone.safetensors and keypoint_head.safetensors "
                    "(fresh optimizer and schedule)")
    ap.add_argument("--save-every", type=int, default=500)
    ap.add_argument("--eval-views", type=int, default=50, help="held-out clips scored at each checkpoint")
    ap.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint_keypoints.pt")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    views = load_views(args.views, args.image)
    probe = load_views(args.holdout, args.image)[:args.eval_views] if args.holdout else []
    size = views[0][0].shape[-1]
    samples = frames_of(views)
    net = KeypointNet(args.width)
    config = {"width": args.width, "image": size, "head": KeypointHead.NAME}
    if args.init:
        theirs = load_backbone(net.backbone, os.path.join(args.init, "backbone.safetensors"))
        if theirs.get("width") != args.width:
            sys.exit(f"train_keypoints: --init {args.init} has width {theirs.get('width')}, not {args.width}")
        if theirs.get("head") == KeypointHead.NAME:
            load_exported(net.head, os.path.join(args.init, "keypoint_head.safetensors"))
        else:
            print(f"train_keypoints: --init {args.init}: its keypoint head is another kind; a new one starts", flush=True)
        print(f"train_keypoints: starting from {args.init}", flush=True)
    opt = torch.optim.Adam(net.parameters(), lr=args.lr)
    os.makedirs(args.out, exist_ok=True)
    ckpt = os.path.join(args.out, "checkpoint_keypoints.pt")
    losses_csv, heldout_csv = os.path.join(args.out, "losses.csv"), os.path.join(args.out, "heldout.csv")
    step = 0
    if args.resume and os.path.exists(ckpt):
        state = torch.load(ckpt)
        net.load_state_dict(state["net"]), opt.load_state_dict(state["optimizer"])
        step = state["step"]
        print(f"train_keypoints: resumed at step {step}", flush=True)
    else:
        start_logs(args.out, "heldout_2d_px")
    rng = random.Random(args.seed + step)
    base = 0.0
    if probe:  # the training frames' mean pose placed in every held-out crop: what a backbone that learnt nothing scores
        mean = torch.stack([v[2] for v in views]).flatten(0, 1).mean(0)
        base = sum(((mean - v[2]).norm(dim=-1) * size / 2).mean().item() for v in probe) / len(probe)
    print(f"train_keypoints: {len(views)} clips ({len(samples)} frames, {size}x{size}), {len(probe)} held out "
          f"(the mean pose scores {base:.2f} px on them); HRNet-W{args.width}", flush=True)

    def record(at, train_loss):
        if not probe:
            return None
        px, loss = evaluate(net, probe)
        with open(losses_csv, "a") as f:
            f.write(f"{at},{'' if train_loss is None else f'{train_loss:.6f}'},{loss:.6f}\n")
        with open(heldout_csv, "a") as f:
            f.write(f"{at},{px:.3f}\n")
        print(f"step {at}: {len(probe)} held-out clips: loss {loss:.4f}, 2-D {px:.2f} px", file=sys.stderr, flush=True)
        return px

    def write(at, px):
        """The weights as they are at step at, in the folder: every checkpoint is also a usable result."""
        result = {"heldout_2d_px": round(px, 2), "heldout_mean_pose_px": round(base, 2), "heldout_views": len(probe)} \
            if px is not None else {}
        meta = dict(config, trained={"stage": "0 (keypoint heatmaps)", "clips": len(views), "steps": at,
                                     "batch": args.batch, "lr": args.lr, "cosine": args.cosine, "init": args.init, **result})
        export_backbone(net.backbone, os.path.join(args.out, "backbone.safetensors"), meta)
        export(net.head, os.path.join(args.out, "keypoint_head.safetensors"), meta)

    if step == 0:
        record(0, None)
    schedule = cosine_schedule(args.steps, args.cosine)
    net.train()
    start, start_step, running, last_px = time.time(), step, None, None
    while step < args.steps:
        opt.param_groups[0]["lr"] = args.lr * schedule(step)
        img, j2d, conf = batch_of(views, [samples[rng.randrange(len(samples))] for _ in range(args.batch)], rng)
        loss = heatmap_loss(net(img), j2d, conf)
        opt.zero_grad()
        loss.backward()
        opt.step()
        step += 1
        running = loss.item() if running is None else 0.95 * running + 0.05 * loss.item()
        if step % 50 == 0 or step == args.steps:
            rate = (step - start_step) * args.batch / max(1e-9, time.time() - start)
            print(f"step {step}/{args.steps} loss {running:.4f} ({rate:.0f} frames/s)", file=sys.stderr, flush=True)
        if step % args.save_every == 0 or step == args.steps:
            last_px = record(step, running)
            write(step, last_px)
            save_checkpoint(ckpt, {"net": net.state_dict(), "optimizer": opt.state_dict(), "step": step})
    if step == start_step:  # resumed at --steps: nothing to train, the weights are written all the same
        last_px = record(step, None)
        write(step, last_px)
    px = last_px
    print(f"train_keypoints: wrote {args.out}/backbone.safetensors" +
          (f"; held-out 2-D {px:.2f} px (mean pose {base:.2f})" if probe else ""), flush=True)


if __name__ == "__main__":
    main()
