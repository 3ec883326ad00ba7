#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""How well training motions cover a test motion: for every test frame, the nearest training frame's
mean joint distance (mm, pelvis at the origin, the root's rotation left out so that heading does not
count), with the same per joint. The training frames are taken with their mirror images (train_prior
augments with them) unless --no-mirror. A learned prior cannot be expected to reconstruct poses much farther
than this from anything it was trained on.

    /usr/bin/python3 vmp/reference/motion_coverage.py --vmp build/vmp/vmp --body BODY.safetensors \\
        --test ../shared/data/cmu/131_01_walk.bvh ../shared/data/cmu/131_02_walk.bvh
"""
import argparse
import os
import sys
import tempfile

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from smpl import axis_angle_to_matrix  # noqa: E402
from train_prior import Body, load_clip, mirror_rotations  # noqa: E402

JOINTS = ("pelvis l_hip r_hip spine1 l_knee r_knee spine2 l_ankle r_ankle spine3 l_foot r_foot neck l_collar "
          "r_collar head l_shoulder r_shoulder l_elbow r_elbow l_wrist r_wrist l_hand r_hand").split()


def rotations_without_root(poses):
    """Axis-angle poses [T, 72] -> local rotations [T, 24, 3, 3] with the root's turned back to identity."""
    R = axis_angle_to_matrix(poses.reshape(-1, 24, 3)).clone()
    R[:, 0] = torch.eye(3)
    return R


def local_joints(body, R):
    j, _ = body.forward(R, torch.zeros(R.shape[0], body.S), torch.zeros(R.shape[0], 3))
    return j - j[:, :1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("train", nargs="+", help="training motions (.bvh CMU skeleton or AMASS-style .npz)")
    ap.add_argument("--test", required=True, help="the motion to compare with them")
    ap.add_argument("--vmp", default="build/vmp/vmp")
    ap.add_argument("--body", required=True)
    ap.add_argument("--no-mirror", action="store_true", help="leave out the mirrored training frames")
    a = ap.parse_args()
    body = Body(a.body)
    with tempfile.TemporaryDirectory() as tmp:
        rotations = [rotations_without_root(load_clip(a.vmp, c, tmp)[0]) for c in a.train]
        if not a.no_mirror:
            rotations += [mirror_rotations(R) for R in rotations]
        train = torch.cat([local_joints(body, R) for R in rotations])
        test = local_joints(body, rotations_without_root(load_clip(a.vmp, a.test, tmp)[0]))
    best_frame, best_joint = [], []
    for chunk in test.split(64):
        d = (chunk[:, None] - train[None]).norm(dim=-1)          # [test, train, 24]
        idx = d.mean(-1).argmin(1)
        per = d[torch.arange(chunk.shape[0]), idx]               # [test, 24]
        best_frame.append(per.mean(-1))
        best_joint.append(per)
    frame = torch.cat(best_frame) * 1000
    joint = torch.cat(best_joint).mean(0) * 1000
    q = frame.quantile(torch.tensor([0.1, 0.5, 0.9])).tolist()
    print(f"{test.shape[0]} test frames vs {train.shape[0]} training frames (25 fps): nearest training frame "
          f"p10 {q[0]:.1f} / median {q[1]:.1f} / p90 {q[2]:.1f} mm")
    print("per joint (mm): " + " ".join(f"{n} {v:.0f}" for n, v in zip(JOINTS, joint.tolist())))


if __name__ == "__main__":
    main()
