#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Stage II: trains the video encoder (docs/MODEL.md §6.5) against a trained motion prior.

    /usr/bin/python3 vmp/reference/train_video.py --prior vmp/data/prior --body BODY.safetensors \\
        --out models/capture --holdout VIEWS_HELD_OUT/ VIEWS/

Dataset: a folder of clips, one .npz each, as `vmp synth` writes them (and as a 3DPW / Human3.6M
converter should: crop each frame around the person's box with `vmp`'s crop rule, then store)
  images     uint8 [T, S, S, 3]  BGR crops, S = the encoder's image size
  joints_2d  [T, 24, 2]          SMPL joints in crop coordinates [-1, 1] (x right, y down)
  conf       [T, 24] (optional)  keypoint confidence; only keypoints with conf > 0.5 count (default 1)
  poses      [T, 72]             SMPL axis-angle in the camera frame (x right, y down, z forward)
  trans      [T, 3]              root translation in the camera frame, metres
  betas      [10]
Loss (the seed paper's Sec. 4.3): L = L_vmp + 100 L_2D, where L_vmp is stage I's loss on the generated
motion (3D joints + 100 limbs + vertices + 1e-5 KL, train_prior.vmp_loss) and L_2D the confidence-masked
mean squared error of the joints projected by the predicted weak-perspective camera,
x = s (X + [cx, cy]) (X: the joints posed without translation). The generated motion is at the prior's
canonical heading; the encoder's clip rotation (orient, docs/MODEL.md D11) turns it into the camera
frame of the labels before either loss (model.to_camera). The generator is frozen except for the
last --finetune steps, at lr 1e-5. --latent and --orient add teacher terms (not the paper's): mu against
the prior's own motion encoder on the clip's true motion, the clip rotation against the true one; the
teacher's own held-out errors, printed first, are the floor this generator allows. Checkpoints in
OUT/checkpoint_video.pt (--resume); the result is a whole model folder: OUT/video_encoder.safetensors and
the (possibly fine-tuned) prior beside it.
"""
import argparse
import json
import os
import random
import shutil
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from model import (VIDEO_TINY, MotionEncoder, MotionGenerator, VideoEncoder,  # noqa: E402
                   export, load_exported, to_camera)
from smpl import axis_angle_to_matrix, rot6d_to_matrix  # noqa: E402
from metrics import mpjpe, pa_mpjpe, root_aligned  # noqa: E402
from train_prior import Body, canonical, cosine_schedule, rot6d, save_checkpoint, start_logs, vmp_loss  # noqa: E402
from synth_views import camera_from_world, load_views, normalized  # noqa: E402
from train_keypoints import KeypointHead, heatmap_loss, load_backbone  # noqa: E402


def canonical_motion(target, camera):
    """A clip's camera-frame label [T, 157] as the prior sees motion: in the world (camera^T), turned about
    the vertical so its first frame faces +z (train_prior.canonical), betas 0; and the clip rotation that
    turns it back into the camera (D11's orient, exactly)."""
    T = target.shape[0]
    R = rot6d_to_matrix(target[:, 3:147].reshape(T, 24, 6))
    world_root = camera.T @ R[:, 0]
    tr = target[:, :3] @ camera  # camera^T applied to each row
    R = torch.cat([world_root[:, None], R[:, 1:]], 1)
    R, tr = canonical(R, tr)
    turn = camera @ world_root[0] @ R[0, 0].T  # canonical -> camera: camera Ry(yaw)
    return torch.cat([tr, rot6d(R).reshape(T, 144), torch.zeros(T, 10)], 1), turn


def self_check():
    """canonical_motion undoes what `vmp synth` does to a world motion (camera C: root rotations and translations
    turned by C), up to the heading: its turn maps the canonical clip onto the camera's exactly, and the canonical
    first frame faces +z. Raises AssertionError otherwise."""
    g = torch.Generator().manual_seed(3)
    T = 5
    world = axis_angle_to_matrix(torch.randn(T, 24, 3, generator=g))
    tr = torch.randn(T, 3, generator=g)
    assert torch.allclose(camera_from_world(0, 0, 0) @ torch.tensor([0.0, 1.0, 0.0]), torch.tensor([0.0, -1.0, 0.0]))
    for yaw, pitch, roll in ((0, 0, 0), (130, 25, -7), (-75, -15, 12)):
        C = camera_from_world(yaw, pitch, roll)
        cam = world.clone()
        cam[:, 0] = C @ world[:, 0]
        label = torch.cat([(tr - tr[0]) @ C.T, rot6d(cam).reshape(T, 144), torch.zeros(T, 10)], 1)
        canon, turn = canonical_motion(label, C)
        R = rot6d_to_matrix(canon[:, 3:9])
        assert torch.allclose(turn @ R, cam[:, 0], atol=1e-5), (yaw, pitch, roll)
        assert torch.allclose(canon[:, :3] @ turn.T, label[:, :3], atol=1e-5), (yaw, pitch, roll)
        assert torch.allclose(canon[:, 9:147], label[:, 9:147], atol=1e-5), "the joints' own rotations stay as they are"
        forward = R[0] @ torch.tensor([0.0, 0.0, 1.0])
        assert abs(forward[0].item()) < 1e-5 and forward[2].item() > 0, forward
        assert abs(torch.det(turn).item() - 1) < 1e-5
    print("train_video.self_check: canonical_motion inverts synth's camera up to the heading")


def prior_encoder(prior):
    """The prior's own motion encoder (the teacher of --latent)."""
    path = os.path.join(prior, "motion_encoder.safetensors")
    if not os.path.exists(path):
        sys.exit(f"train_video: --latent needs the prior's motion encoder, {path}")
    _, meta = safetensors_io.load(path)
    encoder = MotionEncoder(json.loads(meta["config"])).eval()
    load_exported(encoder, path)
    return encoder


def load_generator(prior, frozen=True):
    """The prior's motion generator: (module, its config, its file). Frozen, as the lifters train against it;
    train_video's --finetune tunes it."""
    path = os.path.join(prior, "motion_generator.safetensors")
    if not os.path.exists(path):
        sys.exit(f"train_video: the prior has no motion generator, {path}")
    cfg = json.loads(safetensors_io.load(path)[1]["config"])
    gen = MotionGenerator(cfg)
    load_exported(gen, path)
    if frozen:
        gen.eval()
        for p in gen.parameters():
            p.requires_grad_(False)
    return gen, cfg, path


def decode_and_project(gen, body, mu, orient, valid, cam):
    """The latent decoded by the generator, turned into the camera by the clip rotation and posed: (projected
    joints [B, T, 24, 2], joints [B, T, 24, 3]) as project's; cam [B, T, 3] or anything that reshapes to it."""
    B, T = valid.shape
    return project(body, to_camera(gen(mu, valid)[0], orient, valid), cam.reshape(B, T, 3))


def decoded_joints_loss(gen, body, mu, orient, cam, joints, valid):
    """The 3-D term of the lifters: the latent decoded by the generator and turned into the camera, its joints
    pelvis-aligned against the true ones [B, T, 24, 3]; squared metres, per joint and frame."""
    _, posed = decode_and_project(gen, body, mu, orient, valid, cam)
    aligned = [root_aligned(x.flatten(0, 1), [0]) for x in (posed, joints)]
    return ((aligned[0] - aligned[1]) ** 2).sum(-1).mean()


def round_to_half(*modules):
    """Rounds the modules' floating-point weights to float16 in place: what an --half file stores is what is scored."""
    with torch.no_grad():
        for m in modules:
            for t in m.state_dict().values():
                if t.is_floating_point():
                    t.copy_(t.half().float())


def export_lifter(enc, out, meta, half, generator_path):
    """A lifter's model folder: its video encoder (written through a temporary file) beside a copy of the frozen
    generator it was trained against."""
    tmp = os.path.join(out, "video_encoder.safetensors.tmp")
    export(enc, tmp, meta, half=half)
    os.replace(tmp, os.path.join(out, "video_encoder.safetensors"))
    shutil.copy(generator_path, os.path.join(out, "motion_generator.safetensors"))


def teacher_targets(views, encoder, batch=256):
    """What a perfect encoder would say of each clip: the prior's motion encoder's mu on its true motion
    (canonical_motion) and the true clip rotation, [N, d] and [N, 3, 3]."""
    if any(v[4] is None for v in views):
        sys.exit("train_video: --latent and --orient need clips that say their camera (yaw_deg, pitch_deg, roll_deg)")
    canon = [canonical_motion(v[1], v[4]) for v in views]
    mus = []
    with torch.no_grad():
        for i in range(0, len(canon), batch):
            x = torch.stack([c[0] for c in canon[i:i + batch]])
            mus.append(encoder(x, torch.ones(x.shape[:2], dtype=torch.bool))[0])
    return torch.cat(mus), torch.stack([c[1] for c in canon])


def project(body, motion, cam):
    """Joints of the motion posed without translation, projected: [B, T, 24, 2]."""
    B, T, _ = motion.shape
    R = rot6d_to_matrix(motion[..., 3:147].reshape(B * T, 24, 6))
    joints, _ = body.forward(R, motion[..., 147:147 + body.S].reshape(B * T, -1), torch.zeros(B * T, 3))
    j = joints.reshape(B, T, 24, 3)
    return cam[..., None, :1] * (j[..., :2] + cam[..., None, 1:]), j


class KeypointHeatmaps(torch.nn.Module):
    """A training-only head on HRNet's stage-4 branches (train_keypoints.KeypointHead): one heatmap per SMPL
    joint. Its loss gives the backbone a dense, per-pixel signal of where the joints are from the first step
    (HRNet's own task), where L_vmp and L_2D reach it only through one latent per clip and the frozen
    generator. Not exported: the engine's video encoder is unchanged."""

    def __init__(self, backbone, width, joints=24):
        super().__init__()
        self.head = KeypointHead(width, joints)
        self.branches = None
        backbone.stage4.register_forward_hook(lambda _m, _i, out: setattr(self, "branches", out))

    def loss(self, j2d, conf):
        """train_keypoints.heatmap_loss of the last backbone pass; j2d [N, 24, 2] in [-1, 1]."""
        return heatmap_loss(self.head(self.branches), j2d, conf)


def stage_ii_loss(body, motion, target, mu, logvar, x2d, j2d, conf):
    """L_vmp + 100 L_2D, and L_vmp's 3-D term and L_2D for the log."""
    l_vmp, (l3d, _, _, _) = vmp_loss(body, motion, target, mu, logvar)
    mask = (conf > 0.5).float()[..., None]
    l2d = (((x2d - j2d) ** 2) * mask).sum() / mask.sum().clamp(min=1) / 2
    return l_vmp + 100 * l2d, l3d, l2d


def clip_errors(body, joints, x2d, target, cam, j2d, size):
    """One clip's errors: 3-D pelvis-aligned and PA (mm) of its posed joints [1, T, 24, 3] against the true
    motion's (target [T, 157], posed the same way), and 2-D (crop px of a size-pixel crop) of its projected
    joints x2d [1, T, 24, 2] against the labelled j2d [T, 24, 2]."""
    _, jt = project(body, target[None], cam.reshape(1, target.shape[0], 3))
    return (mpjpe(joints[0], jt[0]).item() * 1000,
            pa_mpjpe(joints[0].double(), jt[0].double()).item() * 1000,
            ((x2d[0] - j2d).norm(dim=-1) * size / 2).mean().item())


def evaluate(enc, gen, body, views, teacher=None):
    """Mean per-joint errors on held-out clips with z = mu: 3-D pelvis-aligned (mm), PA (mm: per-frame
    similarity transform, so a wrong global orientation does not count), 2-D (crop px), and the mean
    stage II loss (as trained, but with z = mu). With teacher (teacher_targets of the views), its mu and
    clip rotation replace the encoder's: the errors a perfect encoder would have with this generator."""
    enc.eval(), gen.eval()
    e3, pa, e2, n, total = 0.0, 0.0, 0.0, 0, 0.0
    with torch.no_grad():
        for i, (img, target, j2d, conf, _) in enumerate(views):
            T = img.shape[0]
            valid = torch.ones(1, T, dtype=torch.bool)
            mu, logvar, cam, _, orient = enc(normalized(img[None]), valid)
            if teacher is not None:
                mu, orient = teacher[0][i:i + 1], rot6d(teacher[1][i:i + 1])
            motion = to_camera(gen(mu, valid)[0], orient, valid)
            x2d, j = project(body, motion, cam.reshape(1, T, 3))
            total += stage_ii_loss(body, motion, target[None], mu, logvar, x2d, j2d[None], conf[None])[0].item()
            errors = clip_errors(body, j, x2d, target, cam, j2d, img.shape[-1])
            e3, pa, e2 = e3 + errors[0], pa + errors[1], e2 + errors[2]
            n += 1
    enc.train()
    return e3 / n, pa / n, e2 / n, total / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("views", help="folder of training clips (see above)")
    ap.add_argument("--prior", required=True, help="model folder with the trained motion_generator.safetensors")
    ap.add_argument("--body", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--holdout", help="folder of held-out clips to report the errors on")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--finetune", type=int, default=100, help="last steps that also train the generator (lr 1e-5)")
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--lr", type=float, default=1e-4)
    ap.add_argument("--cosine", action="store_true", help="decay the learning rate to 0 over --steps (cosine)")
    ap.add_argument("--width", type=int, default=VIDEO_TINY["width"], help="HRNet width (32: HRNet-W32)")
    ap.add_argument("--blocks", type=int, default=VIDEO_TINY["blocks"])
    ap.add_argument("--image", type=int, default=0, help="train at this crop size, shrinking larger crops (0: as stored)")
    ap.add_argument("--init", help="start the video encoder from this model folder's video_encoder.safetensors "
                    "(same config; e.g. one trained against another prior): the backbone's features carry over")
    ap.add_argument("--backbone", help="start the backbone from a train_keypoints.py folder (its backbone.safetensors; "
                    "with --heatmap, its keypoint head too): HRNet pretrained on 2-D keypoints, as the paper starts from "
                    "a pretrained HRNet")
    ap.add_argument("--head-lr", type=float, default=1.0, help="the output heads' learning rate, times --lr")
    ap.add_argument("--heatmap", type=float, default=0.0,
                    help="weight of an auxiliary 2-D keypoint heatmap loss on the backbone (0: the paper's loss alone)")
    ap.add_argument("--logvar-init", type=float, default=-4.0,
                    help="a new run's posterior log-variance (the logvar head starts constant at it; also after --init)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--save-every", type=int, default=200,
                    help="steps between checkpoints; each also scores --eval-views held-out clips into OUT/heldout.csv")
    ap.add_argument("--eval-views", type=int, default=50, help="held-out clips scored at each checkpoint (all at the end)")
    ap.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint_video.pt")
    ap.add_argument("--latent", type=float, default=0.0,
                    help="weight of a teacher term: the squared distance of mu to the prior's own motion encoder's mu "
                         "on the clip's true motion (synth clips only); 0: the paper's loss alone")
    ap.add_argument("--orient", type=float, default=0.0,
                    help="weight of a teacher term on the clip rotation: the squared distance of its matrix to the "
                         "true one (synth clips only)")
    ap.add_argument("--half", action="store_true",
                    help="export float16 weights (half the size in a repository); the final held-out figures are "
                         "measured on the weights so rounded")
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = random.Random(args.seed)
    views = load_views(args.views, args.image)
    held = load_views(args.holdout, args.image) if args.holdout else []
    T, S = views[0][0].shape[0], views[0][0].shape[-1]
    gen, gcfg, _ = load_generator(args.prior, frozen=False)
    w = args.width
    vcfg = dict(VIDEO_TINY, width=w, head=[w, 2 * w, 4 * w, 8 * w], d_model=gcfg["d_model"], blocks=args.blocks,
                max_frames=max(T, 8), image=S)
    enc = VideoEncoder(vcfg)
    with torch.no_grad():  # start at the mean camera of D8: s = 0.9, centred
        enc.cam.bias.copy_(torch.tensor([0.9, 0.0, 0.0]))
    if args.init:
        path = os.path.join(args.init, "video_encoder.safetensors")
        theirs = load_exported(enc, path)
        differ = {k: (theirs.get(k), v) for k, v in vcfg.items() if theirs.get(k) != v}
        if differ:
            sys.exit(f"train_video: --init {args.init}: another video config (theirs, asked): {differ}")
        print(f"train_video: starting the video encoder from {path}", flush=True)
    if args.backbone and not args.resume:  # on --resume the checkpoint holds the whole encoder
        theirs = load_backbone(enc.backbone, os.path.join(args.backbone, "backbone.safetensors"))
        if theirs.get("width") != w:
            sys.exit(f"train_video: --backbone {args.backbone} is HRNet-W{theirs.get('width')}, not W{w}")
        print(f"train_video: starting the backbone from {args.backbone} (held-out 2-D "
              f"{theirs.get('trained', {}).get('heldout_2d_px', '?')} px)", flush=True)
    if not args.resume and not args.init:  # a run from --init keeps the logvar it learnt
        # z = mu + sigma * eps: at PyTorch's init sigma is about 1 in every latent dimension, as wide as the prior
        # N(0, I) itself, so the decoded motion hardly depends on mu and the encoder learns only the mean motion
        # (a run so started gave every clip nearly the same mu, 0.02 apart against a sigma of 0.56, at step
        # 1000). Starting narrow lets the images steer the motion from the first step; the KL term widens what
        # the pictures cannot tell.
        with torch.no_grad():
            enc.logvar.weight.zero_()
            enc.logvar.bias.fill_(args.logvar_init)
    body = Body(args.body)
    teacher_encoder = prior_encoder(args.prior) if args.latent > 0 or args.orient > 0 else None
    teacher = teacher_targets(views, teacher_encoder) if teacher_encoder else None
    if teacher is not None and held:
        probe = held[:args.eval_views]
        mpjpe, pa, px, _ = evaluate(enc, gen, body, probe, teacher_targets(probe, teacher_encoder))
        print(f"train_video: the teacher's own held-out errors (its mu and clip rotation through this generator): "
              f"MPJPE {mpjpe:.1f} mm, PA-MPJPE {pa:.1f} mm", flush=True)
    print(f"train_video: {len(views)} clips of {T} frames ({S}x{S}), {len(held)} held out; video config {json.dumps(vcfg)}",
          flush=True)
    for p in gen.parameters():
        p.requires_grad_(False)
    heatmaps = KeypointHeatmaps(enc.backbone, w) if args.heatmap > 0 else None
    if heatmaps and not args.resume:  # the head of the run the backbone came from, if it kept one
        source = args.backbone or args.init
        if source and os.path.exists(os.path.join(source, "keypoint_head.safetensors")):
            load_exported(heatmaps.head, os.path.join(source, "keypoint_head.safetensors"))
    # The output heads (mu, logvar, cam, orient) may learn faster than the rest: mu must grow from
    # PyTorch's init gain to the prior's spread of latents (std ~0.9 across windows) on an embedding that
    # at first hardly differs between clips, a product of two small factors that Adam's fixed step size
    # escapes slowly.
    heads = [p for m in (enc.mu, enc.logvar, enc.cam, enc.orient) for p in m.parameters()]
    rest = [p for p in enc.parameters() if all(p is not q for q in heads)] + (list(heatmaps.parameters()) if heatmaps else [])
    opt = torch.optim.Adam([{"params": rest, "lr": args.lr}, {"params": heads, "lr": args.lr * args.head_lr}])
    step, ckpt = 0, os.path.join(args.out, "checkpoint_video.pt")
    os.makedirs(args.out, exist_ok=True)
    losses_csv, heldout_csv = os.path.join(args.out, "losses.csv"), os.path.join(args.out, "heldout.csv")
    tuning = False

    def start_tuning():  # the last --finetune steps also train the generator, at lr 1e-5
        for p in gen.parameters():
            p.requires_grad_(True)
        opt.add_param_group({"params": list(gen.parameters()), "lr": 1e-5})
        return True

    if args.resume and os.path.exists(ckpt):
        state = torch.load(ckpt)
        enc.load_state_dict(state["encoder"]), gen.load_state_dict(state["generator"])
        step = state["step"]
        if heatmaps and state.get("heatmaps"):
            heatmaps.load_state_dict(state["heatmaps"])
        if state.get("tuning"):  # the optimizer saved had the generator's group too
            tuning = start_tuning()
        if "optimizer" in state:
            opt.load_state_dict(state["optimizer"])
        rng = random.Random(args.seed + step)
        print(f"train_video: resumed at step {step}", flush=True)
    else:
        start_logs(args.out, "heldout_mpjpe_mm,heldout_pa_mpjpe_mm,heldout_2d_px")
    # Held-out clips scored at each checkpoint: a fixed subset, so the curve moves only with the weights.
    probe = held[:args.eval_views]

    def record(at, train_loss):
        if not probe:
            return
        mpjpe, pa, px, loss = evaluate(enc, gen, body, probe)
        with open(losses_csv, "a") as f:
            f.write(f"{at},{'' if train_loss is None else f'{train_loss:.6f}'},{loss:.6f}\n")
        with open(heldout_csv, "a") as f:
            f.write(f"{at},{mpjpe:.2f},{pa:.2f},{px:.3f}\n")
        print(f"step {at}: {len(probe)} held-out clips: loss {loss:.4f}, MPJPE {mpjpe:.1f} mm, PA-MPJPE {pa:.1f} mm, "
              f"2-D {px:.2f} px", file=sys.stderr, flush=True)

    if held and step == 0:
        record(0, None)
    # lr(step) = lr * schedule(step); on --resume the schedule continues at the saved step.
    schedule = cosine_schedule(args.steps, args.cosine)
    enc.train(), gen.eval()
    start, start_step, running = time.time(), step, None
    valid = torch.ones(args.batch, T, dtype=torch.bool)
    while step < args.steps:
        if not tuning and step >= args.steps - args.finetune:
            tuning = start_tuning()
        opt.param_groups[0]["lr"] = args.lr * schedule(step)
        opt.param_groups[1]["lr"] = args.lr * args.head_lr * schedule(step)
        picks = [rng.randrange(len(views)) for _ in range(args.batch)]
        batch = [views[i] for i in picks]
        img = normalized(torch.stack([b[0] for b in batch]))
        target = torch.stack([b[1] for b in batch])
        j2d = torch.stack([b[2] for b in batch])
        conf = torch.stack([b[3] for b in batch])
        mu, logvar, cam, _, orient = enc(img, valid)
        z = mu + torch.exp(0.5 * logvar) * torch.randn_like(mu)
        motion = to_camera(gen(z, valid)[0], orient, valid)
        x2d, _ = project(body, motion, cam.reshape(args.batch, T, 3))
        loss, l3d, l2d = stage_ii_loss(body, motion, target, mu, logvar, x2d, j2d, conf)
        lmap = heatmaps.loss(j2d.flatten(0, 1), conf.flatten(0, 1)) if heatmaps else None
        if lmap is not None:
            loss = loss + args.heatmap * lmap
        if args.latent > 0:
            loss = loss + args.latent * ((mu - teacher[0][picks]) ** 2).mean()
        if args.orient > 0:
            loss = loss + args.orient * ((rot6d_to_matrix(orient) - teacher[1][picks]) ** 2).sum((-2, -1)).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        step += 1
        running = loss.item() if running is None else 0.95 * running + 0.05 * loss.item()
        if step % 10 == 0 or step == args.steps:
            rate = (step - start_step) / max(1e-9, time.time() - start)
            print(f"step {step}/{args.steps} loss {running:.4f} (3D {l3d.item():.4f} 2D {l2d.item():.5f}"
                  + (f" heatmaps {lmap.item():.4f}" if lmap is not None else "") + f") {rate:.2f} steps/s"
                  + (" [generator tuning]" if tuning else ""), file=sys.stderr, flush=True)
        if step % args.save_every == 0 or step == args.steps:
            record(step, running)
            save_checkpoint(ckpt, {"encoder": enc.state_dict(), "generator": gen.state_dict(),
                                   "optimizer": opt.state_dict(), "step": step, "tuning": tuning,
                                   "heatmaps": heatmaps.state_dict() if heatmaps else None})
    if args.half:  # what is scored below is what is stored
        round_to_half(enc, gen)
    result = {}
    if held:
        mpjpe, pa, px, _ = evaluate(enc, gen, body, held)
        result = {"heldout_mpjpe_mm": round(mpjpe, 1), "heldout_pa_mpjpe_mm": round(pa, 1), "heldout_2d_px": round(px, 2),
                  "heldout_views": len(held)}
        print("train_video: held-out after training: MPJPE %.1f mm, PA-MPJPE %.1f mm, 2-D %.2f px (%d clips)"
              % (mpjpe, pa, px, len(held)), flush=True)
    enc.eval(), gen.eval()
    meta = dict(vcfg, trained={"stage": "II (video encoder)", "views": len(views), "steps": step, "batch": args.batch,
                               "lr": args.lr, "cosine": args.cosine, "init": args.init, "backbone": args.backbone, "logvar_init": args.logvar_init, "heatmap": args.heatmap, "head_lr": args.head_lr,
                               "latent": args.latent, "orient": args.orient,
                               "finetune": args.finetune, "float16": args.half,
                               **result})
    export(enc, os.path.join(args.out, "video_encoder.safetensors"), meta, half=args.half)
    if heatmaps:  # training-only, for --init: a later run's heatmap loss starts where this one stopped
        export(heatmaps.head, os.path.join(args.out, "keypoint_head.safetensors"), meta, half=args.half)
    export(gen, os.path.join(args.out, "motion_generator.safetensors"), dict(gcfg, stage_ii_finetuned=args.finetune),
           half=args.half)
    enc_src = os.path.join(args.prior, "motion_encoder.safetensors")
    if os.path.exists(enc_src) and os.path.abspath(args.prior) != os.path.abspath(args.out):
        shutil.copyfile(enc_src, os.path.join(args.out, "motion_encoder.safetensors"))
    print(f"train_video: wrote the model folder {args.out}", flush=True)


if __name__ == "__main__":
    main()
