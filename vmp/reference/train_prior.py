#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Stage I: trains the motion prior (motion encoder + generator, docs/MODEL.md §3-4) on motion clips.

    /usr/bin/python3 vmp/reference/train_prior.py --vmp build/vmp/vmp --body BODY.safetensors \\
        --out models/prior ../shared/data/cmu/131_02_walk.bvh [more .bvh / .npz ...]
    /usr/bin/python3 vmp/reference/train_prior.py --dataset DATASET --body BODY.safetensors --out models/prior

With --dataset (a folder `vmp dataset` made): its training clips, already SMPL at 25 fps, and every
--save-every steps the loss on a fixed set of windows of its validation clips (the same noise each
time), both written to OUT/losses.csv; the dataset's summary and terms go into the metadata.

Data: every file is converted to an SMPL motion at 25 fps by `vmp convert` (AMASS-style .npz, and CMU-
skeleton .bvh retargeted onto the body: one implementation, the C++ one). Clips of --frames frames are
drawn at random (from clips drawn uniformly, with --draw duration in proportion to their length, or with
--draw weight by the dataset's weights, balanced by source and kind of motion),
with augmentation: speed changes (x0.8 .. x1.25, by interpolation) and mirroring (left/right swapped,
the reflection conjugating every rotation); each clip is then turned about the vertical to face +z at
its first frame (canonical heading; rectify does the same and turns back). Gaussian noise is added to
the encoder's input only (the rectifier learns to remove it): on the 6D components (--noise), or as a
random rotation of every joint (--noise-rot, the noise of noisy_motion.py).

Loss (the seed paper's Sec. 4.3): L = L_3D + 100 L_limb + L_vertices + 1e-5 L_KL, where
  L_3D       mean squared error of the 24 SMPL joints (metres, translation relative to the clip start),
  L_limb     mean squared error of the 23 limb vectors (joint minus parent joint)  [CHOICE: the paper
             names the term only; limb vectors carry bone direction and length],
  L_vertices mean squared error of every 10th mesh vertex (of the body given with --body),
  L_KL       ACTOR's -0.5 sum(1 + logvar - mu^2 - exp(logvar)), summed over batch and dimensions.
AdamW at --lr (1e-4 as the paper; --weight-decay 0, the default, is plain Adam; --cosine decays it).
Checkpoints every --save-every steps to OUT/checkpoint.pt (--resume continues from it; with --steps at
the saved step it only exports again); the result is exported to OUT/motion_encoder.safetensors and
OUT/motion_generator.safetensors with the config, the training settings and (with --dataset) the data's
terms (data_terms below) in the metadata.
"""
import argparse
import bisect
import itertools
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from model import MotionEncoder, MotionGenerator, export  # noqa: E402
from smpl import axis_angle_to_matrix, rot6d_to_matrix  # noqa: E402

PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]
MIRROR = [0, 2, 1, 3, 5, 4, 6, 8, 7, 9, 11, 10, 12, 14, 13, 15, 17, 16, 19, 18, 21, 20, 23, 22]
FEATURES = 157
MIRROR_X = torch.diag(torch.tensor([-1.0, 1.0, 1.0]))


def mirror_rotations(R):
    """Local joint rotations [..., 24, 3, 3] of the motion mirrored in x (x -> -x), left and right swapped:
    the reflection conjugates every rotation. The translation mirrors as trans @ MIRROR_X."""
    return (MIRROR_X @ R @ MIRROR_X)[..., MIRROR, :, :]


def mirrored_motion(m):
    """Features [..., 157] of the motion mirrored in x (x -> -x through the origin): mirror_rotations on the 6D
    rows and the translation's x negated; the betas stay. vmp::mirror_features does the same in C++."""
    out = m.clone()
    out[..., 0] = -m[..., 0]
    d6 = m[..., 3:147].reshape(*m.shape[:-1], 24, 6)[..., MIRROR, :]
    out[..., 3:147] = (d6 * torch.tensor([1.0, -1.0, -1.0, -1.0, 1.0, 1.0])).flatten(-2)  # F R F on rows 0 and 1
    return out


def load_clip(vmp, path, tmp):
    """(poses [T, 72] axis-angle, trans [T, 3]) at 25 fps, through `vmp convert`."""
    out = os.path.join(tmp, f"clip{abs(hash(path))}.npz")
    subprocess.run([vmp, "convert", path, "-o", out, "--fps", "25"], check=True, stdout=subprocess.DEVNULL)
    d = np.load(out)
    return torch.tensor(d["poses"], dtype=torch.float32), torch.tensor(d["trans"], dtype=torch.float32)


def load_dataset(folder, equal_databases=False):
    """(train clips, validation clips, the dataset's summary, the training clips' weights) of a `vmp
    dataset` folder: its .npz clips (SMPL at the dataset's rate, which must be 25 fps) as (poses, trans),
    and each training clip's sampling weight (balanced by source and kind; None in a dataset made
    before vmp wrote weights). With `equal_databases` each source database (dataset.json's `database`, CMU's
    conversions as one) weighs the same in total instead of the square root of its minutes."""
    with open(os.path.join(folder, "dataset.json")) as f:
        doc = json.load(f)
    if doc.get("fps") != 25:
        sys.exit(f"train_prior: {folder} is at {doc.get('fps')} fps; the prior trains at 25 (vmp dataset --fps 25)")
    split, weights, databases = {"train": [], "validation": []}, [], []
    for c in doc["clips"]:
        d = np.load(os.path.join(folder, c["file"]))
        split[c["split"]].append((torch.tensor(d["poses"], dtype=torch.float32), torch.tensor(d["trans"], dtype=torch.float32)))
        if c["split"] == "train":
            weights.append(c.get("weight"))
            databases.append(c.get("database"))
    if any(w is None for w in weights) or not any(weights):
        weights = None
    elif equal_databases:
        if any(db is None for db in databases):
            sys.exit(f"train_prior: --equal-databases needs a {folder}/dataset.json that names each clip's database "
                     "(make it again with vmp dataset)")
        weights = equal_database_shares(weights, databases)
    return split["train"], split["validation"], doc["summary"], weights


def equal_database_shares(weights, databases):
    """The same weights rescaled so that every database's clips together weigh the same (the kinds and
    clips within a database keep their proportions)."""
    totals = {}
    for w, db in zip(weights, databases):
        totals[db] = totals.get(db, 0.0) + w
    return [w / totals[db] / len(totals) for w, db in zip(weights, databases)]


CMU_ACKNOWLEDGEMENT = ("The data used in this project was obtained from mocap.cs.cmu.edu. The database was created "
                       "with funding from NSF EIA-0196217.")


def data_terms(summary):
    """What the weights inherit from their training data: each source's terms (the nearest LICENSE's
    first line, from `vmp dataset`), whether any of them is non-commercial, the CMU acknowledgement when
    CMU motion is in it, and one line saying so."""
    terms = {group: s.get("terms", "") for group, s in summary.items()}
    non_commercial = sorted(g for g, t in terms.items() if "noncommercial" in t.replace("-", "").replace(" ", "").lower())
    cmu = sorted(g for g in terms if g.lower().startswith("cmu"))
    note = []
    if non_commercial:
        t = terms[non_commercial[0]]
        note.append(f"Trained in part on {', '.join(non_commercial)} ({'Creative Commons ' * t.startswith('Attribution')}{t}): "
                    "these weights are for non-commercial use only.")
    if cmu:
        note.append(CMU_ACKNOWLEDGEMENT)
    return {"sources": terms, "non_commercial": bool(non_commercial), "acknowledgement": CMU_ACKNOWLEDGEMENT if cmu else "",
            "note": " ".join(note)}


def rot6d(R):
    return R[..., :2, :].reshape(*R.shape[:-2], 6)  # the first two rows (pytorch3d / ACTOR)


class Body:
    """The parts of SMPL the losses need, precomputed: rest joints and their shape directions, and a
    vertex subset with its template, shape and pose directions and skinning weights."""

    def __init__(self, path, every=10):
        t, _ = safetensors_io.load(path)
        f = lambda k: torch.tensor(np.array(t[k]), dtype=torch.float32)  # noqa: E731
        v, sd, pd, jr, w = f("v_template"), f("shapedirs"), f("posedirs"), f("J_regressor"), f("weights")
        self.J = jr @ v                                      # [24, 3]
        self.J_dirs = torch.einsum("jv,vks->jks", jr, sd)    # [24, 3, S]
        idx = torch.arange(0, v.shape[0], every)
        self.v, self.v_dirs, self.pd, self.w = v[idx], sd[idx], pd[idx], w[idx]
        self.S = sd.shape[2]

    def bones(self, rotmats, betas):
        """rotmats [N, 24, 3, 3], betas [N, S] -> the rest joints J [N, 24, 3] and each bone's pose without
        translation: rotation G_R [N, 24, 3, 3] and where its joint lands, G_t [N, 24, 3]; a rest point p
        riding on bone i lands at G_R[i] (p - J[i]) + G_t[i]."""
        J = self.J[None] + torch.einsum("jks,ns->njk", self.J_dirs, betas)
        G_R, G_t = [rotmats[:, 0]], [J[:, 0]]
        for i in range(1, 24):
            p = PARENTS[i]
            G_R.append(G_R[p] @ rotmats[:, i])
            G_t.append((G_R[p] @ (J[:, i] - J[:, p])[..., None])[..., 0] + G_t[p])
        return J, torch.stack(G_R, 1), torch.stack(G_t, 1)

    def forward(self, rotmats, betas, trans):
        """rotmats [N, 24, 3, 3], betas [N, S], trans [N, 3] -> joints [N, 24, 3], vertex subset [N, n, 3]."""
        N = rotmats.shape[0]
        J, G_R, G_t = self.bones(rotmats, betas)
        v = self.v[None] + torch.einsum("vks,ns->nvk", self.v_dirs, betas)
        eye = torch.eye(3)
        v = v + torch.einsum("np,vkp->nvk", (rotmats[:, 1:] - eye).reshape(N, 207), self.pd)
        A_t = G_t - (G_R @ J[..., None])[..., 0]
        T_R = torch.einsum("vj,njrc->nvrc", self.w, G_R)
        T_t = torch.einsum("vj,njr->nvr", self.w, A_t)
        verts = (T_R @ v[..., None])[..., 0] + T_t + trans[:, None]
        return G_t + trans[:, None], verts


def grown_state(module, tensors):
    """An init's tensors as torch tensors for `module`. Where the module's feed-forward is wider (--ff above the
    init's), every layer's new hidden units keep the module's own random input weights and get zero output
    weights, so the grown model computes what the init did and training starts from there (a
    function-preserving widening, Net2Net's idea). A name the module lacks passes through, for
    load_state_dict to name."""
    state = module.state_dict()
    out = {}
    for k, v in tensors.items():
        v = torch.tensor(np.array(v))
        mine = state.get(k)
        if mine is not None and v.shape != mine.shape:
            grown = mine.clone()
            if k.endswith("linear1.weight") or k.endswith("linear1.bias"):
                grown[: v.shape[0]] = v
            elif k.endswith("linear2.weight"):
                grown.zero_()
                grown[:, : v.shape[1]] = v
            else:
                sys.exit(f"train_prior: cannot grow {k} from {tuple(v.shape)} to {tuple(mine.shape)}")
            v = grown
        out[k] = v
    return out


def self_check():
    """grown_state keeps what a model computes (encoder and generator, a doubled feed-forward), and
    equal_database_shares gives every database the same total (tests/training_smoke.cmake runs this)."""
    torch.manual_seed(0)
    base = dict(features=FEATURES, d_model=32, heads=4, ff=48, layers=2, mapping_layers=8, dropout=0.0, frames=8)
    x, z, valid = torch.randn(2, 8, FEATURES), torch.randn(2, 32), torch.ones(2, 8, dtype=torch.bool)
    for cls, run in ((MotionEncoder, lambda m: m(x, valid)[0]), (MotionGenerator, lambda m: m(z, valid)[0])):
        small, wide = cls(base).eval(), cls(dict(base, ff=96)).eval()
        wide.load_state_dict(grown_state(wide, {k: v.numpy() for k, v in small.state_dict().items()}))
        with torch.no_grad():
            err = (run(small) - run(wide)).abs().max().item()
        assert err < 1e-5, f"grown_state changed {cls.__name__}'s output by {err}"
    shares = equal_database_shares([1.0, 1.0, 2.0, 4.0], ["bandai", "cmu", "cmu", "hdm05"])
    assert abs(sum(shares[1:3]) - 1 / 3) < 1e-12 and abs(shares[0] - 1 / 3) < 1e-12 and abs(shares[3] - 1 / 3) < 1e-12
    assert abs(shares[2] / shares[1] - 2.0) < 1e-12, "the clips within a database keep their proportions"
    R = rot6d_to_matrix(torch.randn(3, 24, 6))
    m = torch.cat([torch.randn(3, 3), R[..., :2, :].flatten(-3), torch.randn(3, 10)], -1)
    mm = mirrored_motion(m)
    assert torch.allclose(rot6d_to_matrix(mm[:, 3:147].reshape(3, 24, 6)), mirror_rotations(R), atol=1e-6)
    assert torch.equal(mirrored_motion(mm), m) and torch.equal(mm[:, 147:], m[:, 147:])
    print("train_prior self-check: grown feed-forward unchanged, database shares equal, mirrored motion = "
          "mirror_rotations", flush=True)


def augmented_window(clips, T, rng, cumulative=None):
    """One training clip [T, 157] (translation relative to its first frame, betas 0), from a clip drawn
    uniformly, or with `cumulative` (running totals of the clips' weights) in proportion to its weight."""
    pick = rng.randrange(len(clips)) if cumulative is None else bisect.bisect(cumulative, rng.random() * cumulative[-1])
    poses, trans = clips[min(pick, len(clips) - 1)]
    speed = math.exp(rng.uniform(math.log(0.8), math.log(1.25)))
    span, last = (T - 1) * speed, poses.shape[0] - 1
    if last < span:
        # Shorter than the window at this speed (an HDM05 hop is 12 frames): the whole clip at a random
        # place in the window, its first and last poses held before and after it (standing still around
        # the hop), never stretched to fill the window (that would change the motion's speed).
        start, offset = 0.0, rng.randint(0, T - 1 - int(last / speed))
    else:
        start, offset = rng.uniform(0, last - span), 0
    times = torch.tensor([min(max(start + speed * (k - offset), 0.0), float(last)) for k in range(T)], dtype=torch.float32)
    a = times.floor().long().clamp(max=poses.shape[0] - 1)
    b = (a + 1).clamp(max=poses.shape[0] - 1)
    w = (times - a.float())[:, None]
    R = axis_angle_to_matrix(poses.reshape(-1, 24, 3))
    d6 = rot6d(R)                                            # [T_clip, 24, 6]
    d6 = (1 - w[..., None]) * d6[a] + w[..., None] * d6[b]
    tr = (1 - w) * trans[a] + w * trans[b]
    R = rot6d_to_matrix(d6)                                  # back to proper rotations
    tr = tr - tr[0]
    if rng.random() < 0.5:  # mirror: x -> -x, left <-> right
        R = mirror_rotations(R)
        tr = tr @ MIRROR_X
    R, tr = canonical(R, tr)
    return torch.cat([tr, rot6d(R).reshape(T, 144), torch.zeros(T, 10)], dim=1)


def canonical(R, tr):
    """The clip turned about the vertical so that its first frame faces +z (vmp::canonical_heading
    does the same on the C++ side before encoding and turns the decoded clip back): the prior never
    has to encode which way the clip walks."""
    f = R[0, 0] @ torch.tensor([0.0, 0.0, 1.0])
    yaw = math.atan2(f[0].item(), f[2].item())
    c, s = math.cos(-yaw), math.sin(-yaw)
    Ry = torch.tensor([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    R = R.clone()
    R[:, 0] = Ry @ R[:, 0]
    return R, tr @ Ry.T


def rotation_noise(d6, std):
    """6D rotations [..., 144] each turned by a random rotation with axis-angle components ~ N(0, std)."""
    R = rot6d_to_matrix(d6.reshape(-1, 24, 6))
    E = axis_angle_to_matrix(std * torch.randn(R.shape[0] * 24, 3)).reshape(R.shape)
    return rot6d(R @ E).reshape(d6.shape)


def cosine_schedule(horizon, on=True):
    """The learning rate's factor at a step: a cosine from 1 to 0 over `horizon` steps, then 0 (1 throughout if not on)."""
    return (lambda s: 0.5 * (1 + math.cos(math.pi * min(s, horizon) / horizon))) if on else (lambda s: 1.0)


def start_logs(out, heldout_columns):
    """A new run's OUT/losses.csv (step, training and held-out loss) and OUT/heldout.csv (step and the given
    held-out metrics), header only: what the held-out scoring of train_video.py and train_keypoints.py appends
    to."""
    losses_csv, heldout_csv = os.path.join(out, "losses.csv"), os.path.join(out, "heldout.csv")
    for path, header in ((losses_csv, "step,train_loss,heldout_loss"), (heldout_csv, "step," + heldout_columns)):
        with open(path, "w") as f:
            f.write(header + "\n")


def save_checkpoint(path, state):
    """torch.save through a temporary file and a rename: an interrupted run keeps the last whole one."""
    torch.save(state, path + ".partial")
    os.replace(path + ".partial", path)


def losses(body, pred, target, mu, logvar):
    B, T, _ = pred.shape
    def pose(x):
        R = rot6d_to_matrix(x[..., 3:147].reshape(B * T, 24, 6))
        return body.forward(R, x[..., 147:147 + body.S].reshape(B * T, -1)[:, :body.S], x[..., :3].reshape(B * T, 3))
    jp, vp = pose(pred)
    jt, vt = pose(target)
    limb = lambda j: j[:, 1:] - j[:, PARENTS[1:]]  # noqa: E731
    l3d = ((jp - jt) ** 2).sum(-1).mean()
    llimb = ((limb(jp) - limb(jt)) ** 2).sum(-1).mean()
    lvert = ((vp - vt) ** 2).sum(-1).mean()
    kl = -0.5 * torch.sum(1 + logvar - mu ** 2 - logvar.exp())
    return l3d, llimb, lvert, kl


def vmp_loss(body, pred, target, mu, logvar):
    """L_vmp = L_3D + 100 L_limb + L_vertices + 1e-5 L_KL (both stages train on it) and its four terms."""
    l3d, llimb, lvert, kl = losses(body, pred, target, mu, logvar)
    return l3d + 100 * llimb + lvert + 1e-5 * kl, (l3d, llimb, lvert, kl)


def rotation_loss(pred, target):
    """The mean squared Frobenius distance between the predicted and the true rotation of every joint and frame
    (ACTOR's rc term, on matrices): the positions and the vertices leave a bone's turn about its own axis
    nearly free, and without this the generator invents such twists (a knee turned 145 degrees about the shin,
    the ankle turned back), which a skinned character shows and rectify's guard reads as disagreement."""
    B, T, _ = pred.shape
    Rp = rot6d_to_matrix(pred[..., 3:147].reshape(B * T, 24, 6))
    Rt = rot6d_to_matrix(target[..., 3:147].reshape(B * T, 24, 6))
    return ((Rp - Rt) ** 2).sum((-1, -2)).mean()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("clips", nargs="*", help="training motions: .bvh (any rig vmp knows), .amc or AMASS-style .npz")
    ap.add_argument("--dataset", help="a `vmp dataset` folder: train on its training clips, report its validation loss")
    ap.add_argument("--val-windows", type=int, default=256, help="validation windows drawn once (with --dataset)")
    ap.add_argument("--out", required=True, help="output model folder")
    ap.add_argument("--vmp", default="build/vmp/vmp", help="the vmp tool (converts the clips)")
    ap.add_argument("--body", required=True, help="SMPL-format body (.safetensors), e.g. from `vmp init-model`")
    ap.add_argument("--d-model", type=int, default=64)
    ap.add_argument("--layers", type=int, default=4)
    ap.add_argument("--ff", type=int, default=128)
    ap.add_argument("--heads", type=int, default=4)
    ap.add_argument("--frames", type=int, default=16, help="clip length at 25 fps")
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--lr", type=float, default=1e-4)
    ap.add_argument("--mapping-speed", type=float, default=1.0,
                    help="multiplies the mapping network's learning rate (StyleGAN: 1, i.e. 100x slower than the rest)")
    ap.add_argument("--sample-scale", type=float, default=1.0,
                    help="scales the posterior noise of the reparameterisation (1: the VAE; smaller favours "
                         "reconstruction, i.e. rectify, over sampling from N(0, I))")
    ap.add_argument("--noise", type=float, default=0.05, help="std of the noise on the input's 6D rotations")
    ap.add_argument("--noise-rot", type=float, default=0.0,
                    help="instead of --noise: every joint of every input frame turned by a random rotation whose "
                         "axis-angle components have this std (radians), the noise model of noisy_motion.py")
    ap.add_argument("--dropout", type=float, default=0.1, help="dropout of the transformer layers")
    ap.add_argument("--weight-decay", type=float, default=0.0, help="AdamW's decoupled weight decay")
    ap.add_argument("--cosine", action="store_true", help="decay the learning rate to 0 over --steps (cosine)")
    ap.add_argument("--cosine-steps", type=int, default=0,
                    help="the cosine's length when not --steps (e.g. a run stopped early, then resumed with a shorter one)")
    ap.add_argument("--noise-trans", type=float, default=0.02, help="std of the noise on its translation, metres")
    ap.add_argument("--draw", choices=["clip", "duration", "weight"], default="clip",
                    help="training windows from clips drawn uniformly (clip), or in proportion to their length "
                         "(duration: every second of motion as likely; long takes are not under-weighted), or by the "
                         "dataset's weights (weight: balanced by source and kind of motion, dataset.json's weight_rule)")
    ap.add_argument("--equal-databases", action="store_true",
                    help="with --draw weight: every source database (CMU's conversions as one) drawn as often as the others, "
                         "instead of as the square root of its minutes (kinds and clips within one keep the dataset's weights)")
    ap.add_argument("--rotation-weight", type=float, default=0.0,
                    help="weight of a term on the joints' rotations themselves (rotation_loss), beside L_vmp's "
                         "positions and vertices")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--save-every", type=int, default=500)
    ap.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    ap.add_argument("--init", help="start from the weights of an exported prior (a model folder, e.g. vmp/data/prior) "
                                   "with a fresh optimizer; its config must be the one asked for")
    ap.add_argument("--threads", type=int, default=0, help="torch threads (0: torch's default)")
    args = ap.parse_args()
    if args.equal_databases and args.draw != "weight":
        sys.exit("train_prior: --equal-databases rescales the dataset's weights: it needs --draw weight")
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    rng = random.Random(args.seed)
    os.makedirs(args.out, exist_ok=True)
    cfg = {"features": FEATURES, "d_model": args.d_model, "heads": args.heads, "ff": args.ff, "layers": args.layers,
           "mapping_layers": 8, "dropout": args.dropout, "frames": args.frames}
    if bool(args.dataset) == bool(args.clips):
        sys.exit("train_prior: give motion files or --dataset, one of the two")
    val_clips, summary, weights = [], None, None
    if args.dataset:
        clips, val_clips, summary, weights = load_dataset(args.dataset, args.equal_databases)
        if not clips:
            sys.exit(f"train_prior: {args.dataset} has no training clips")
    else:
        with tempfile.TemporaryDirectory() as tmp:
            clips = [load_clip(args.vmp, c, tmp) for c in args.clips]
    print(f"train_prior: {len(clips)} clips, {sum(p.shape[0] for p, _ in clips)} frames at 25 fps; config {json.dumps(cfg)}",
          flush=True)
    body = Body(args.body)
    enc, gen = MotionEncoder(cfg), MotionGenerator(cfg)
    if args.init:
        for module, name in ((enc, "motion_encoder"), (gen, "motion_generator")):
            tensors, meta = safetensors_io.load(os.path.join(args.init, name + ".safetensors"))
            theirs = json.loads(meta["config"])
            # A wider feed-forward than the init's is grown into (grown_state); anything else must match.
            wider = isinstance(theirs.get("ff"), int) and theirs["ff"] < cfg["ff"]
            differ = {k: (theirs.get(k), v) for k, v in cfg.items()
                      if k != "dropout" and not (k == "ff" and wider) and theirs.get(k) != v}
            if differ:
                sys.exit(f"train_prior: --init {args.init}: {name} has another config (theirs, asked): {differ}")
            module.load_state_dict(grown_state(module, tensors))  # the init's tensors as they are where no width differs
        print(f"train_prior: starting from the weights in {args.init}" +
              (f" (feed-forward grown from {theirs['ff']} to {cfg['ff']})" if wider else ""), flush=True)
    # Validation: the same windows, noise and latent draws at every check (seeded once), so the curve
    # moves only with the weights.
    val_batches = []
    if val_clips:
        vrng, vgen = random.Random(12345), torch.Generator().manual_seed(12345)
        for first in range(0, args.val_windows, args.batch):
            n = min(args.batch, args.val_windows - first)
            target = torch.stack([augmented_window(val_clips, args.frames, vrng) for _ in range(n)])
            noisy = target.clone()
            if args.noise_rot > 0:
                noisy[..., 3:147] = rotation_noise(noisy[..., 3:147], args.noise_rot)
            else:
                noisy[..., 3:147] += args.noise * torch.randn(noisy[..., 3:147].shape, generator=vgen)
            noisy[..., :3] += args.noise_trans * torch.randn(noisy[..., :3].shape, generator=vgen)
            val_batches.append((target, noisy))
        print(f"train_prior: validation: {len(val_clips)} clips, {args.val_windows} fixed windows", flush=True)

    def validation_loss():
        enc.eval(), gen.eval()
        total, rotations, count = 0.0, 0.0, 0
        with torch.no_grad():
            for target, noisy in val_batches:
                valid_v = torch.ones(target.shape[0], target.shape[1], dtype=torch.bool)
                mu, logvar = enc(noisy, valid_v)
                pred, _ = gen(mu, valid_v)  # the mean, as rectify decodes it
                loss_v, _ = vmp_loss(body, pred, target, mu, logvar)
                total, count = total + loss_v.item() * target.shape[0], count + target.shape[0]
                rotations += rotation_loss(pred, target).item() * target.shape[0]
        enc.train(), gen.train()
        print(f"validation rotation term {rotations / count:.4f}", file=sys.stderr, flush=True)
        return total / count

    losses_csv = os.path.join(args.out, "losses.csv")
    if not (args.resume and os.path.exists(losses_csv)):
        with open(losses_csv, "w") as f:
            f.write("step,train_loss,validation_loss\n")
    # The mapping network stores its weights divided by lr_mult (StyleGAN's equalized learning rate),
    # so Adam moves it lr_mult times slower than the rest; --mapping-speed undoes that by that factor.
    mapping = list(gen.mapping.parameters())
    others = [p for p in list(enc.parameters()) + list(gen.parameters()) if all(p is not q for q in mapping)]
    opt = torch.optim.AdamW([{"params": others, "lr": args.lr}, {"params": mapping, "lr": args.lr * args.mapping_speed}],
                            weight_decay=args.weight_decay)
    # On --resume the schedule restarts at the saved step (last_epoch below), not at 0.
    horizon = args.cosine_steps or args.steps
    schedule = cosine_schedule(horizon, args.cosine)
    step, ckpt = 0, os.path.join(args.out, "checkpoint.pt")
    if args.resume and os.path.exists(ckpt):
        state = torch.load(ckpt)
        enc.load_state_dict(state["encoder"])
        gen.load_state_dict(state["generator"])
        opt.load_state_dict(state["optimizer"])
        step, rng = state["step"], random.Random(state["seed"] + state["step"])
        print(f"train_prior: resumed at step {step}", flush=True)
    for g in opt.param_groups:
        g.setdefault("initial_lr", g["lr"])
    sched = torch.optim.lr_scheduler.LambdaLR(opt, schedule, last_epoch=step - 1)
    enc.train(), gen.train()
    T, start, running = args.frames, time.time(), None
    if args.draw == "weight" and weights is None:
        sys.exit("train_prior: --draw weight needs a --dataset whose dataset.json has weights (make it again with vmp dataset)")
    cumulative = (list(itertools.accumulate(p.shape[0] for p, _ in clips)) if args.draw == "duration" else
                  list(itertools.accumulate(weights)) if args.draw == "weight" else None)
    valid = torch.ones(args.batch, T, dtype=torch.bool)
    tty = sys.stderr.isatty()
    while step < args.steps:
        target = torch.stack([augmented_window(clips, T, rng, cumulative) for _ in range(args.batch)])
        noisy = target.clone()
        if args.noise_rot > 0:
            noisy[..., 3:147] = rotation_noise(noisy[..., 3:147], args.noise_rot)
        else:
            noisy[..., 3:147] += args.noise * torch.randn_like(noisy[..., 3:147])
        noisy[..., :3] += args.noise_trans * torch.randn_like(noisy[..., :3])
        mu, logvar = enc(noisy, valid)
        z = mu + args.sample_scale * torch.exp(0.5 * logvar) * torch.randn_like(mu)
        pred, _ = gen(z, valid)
        loss, (l3d, llimb, lvert, kl) = vmp_loss(body, pred, target, mu, logvar)
        lrot = rotation_loss(pred, target)
        if args.rotation_weight:
            loss = loss + args.rotation_weight * lrot
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        step += 1
        running = loss.item() if running is None else 0.98 * running + 0.02 * loss.item()
        if step % 20 == 0 or step == args.steps:
            rate = step / max(1e-9, time.time() - start) if not args.resume else 0
            line = (f"step {step}/{args.steps} loss {running:.5f} (3D {l3d.item():.5f} limb {llimb.item():.6f} "
                    f"verts {lvert.item():.5f} rotations {lrot.item():.4f} KL {kl.item():.1f})" + (f" {rate:.1f} steps/s" if rate else ""))
            print(("\r" + line) if tty else line, end="" if tty else "\n", file=sys.stderr, flush=True)
        if step % args.save_every == 0 or step == args.steps:
            val = validation_loss() if val_batches else float("nan")
            with open(losses_csv, "a") as f:
                f.write(f"{step},{running:.6f},{val:.6f}\n")
            if val_batches:
                print(("\n" if tty else "") + f"step {step}: validation loss {val:.5f}", file=sys.stderr, flush=True)
            save_checkpoint(ckpt, {"encoder": enc.state_dict(), "generator": gen.state_dict(),
                                   "optimizer": opt.state_dict(), "step": step, "seed": args.seed})
    if tty:
        print(file=sys.stderr)
    data = {"dataset": os.path.abspath(args.dataset), "summary": summary} if args.dataset else None
    meta = dict(cfg, trained={"stage": "I (motion prior)", "clips": [os.path.basename(c) for c in args.clips], "data": data,
                              "steps": step, "batch": args.batch, "lr": args.lr, "mapping_speed": args.mapping_speed,
                              "sample_scale": args.sample_scale, "init": args.init, "draw": args.draw,
                              "noise": args.noise, "noise_rot": args.noise_rot, "dropout": args.dropout,
                              "weight_decay": args.weight_decay, "cosine": args.cosine, "cosine_steps": horizon,
                              "noise_trans": args.noise_trans, "rotation_weight": args.rotation_weight,
                              "equal_databases": args.equal_databases})
    if summary is not None:
        meta["terms"] = data_terms(summary)
    if running is None and os.path.exists(losses_csv):  # resumed at the end: the last logged loss
        with open(losses_csv) as f:
            rows = [r.split(",") for r in f.read().split("\n")[1:] if r]
        if rows:
            running = float(rows[-1][1])
    if running is not None:
        meta["trained"]["final_loss"] = round(running, 6)
    enc.eval(), gen.eval()
    export(enc, os.path.join(args.out, "motion_encoder.safetensors"), meta)
    export(gen, os.path.join(args.out, "motion_generator.safetensors"), meta)
    print(f"train_prior: wrote {args.out}/motion_encoder.safetensors and motion_generator.safetensors", flush=True)


if __name__ == "__main__":
    main()
