# SPDX-License-Identifier: MIT
"""The labelled views `vmp synth` writes (view_*.npz), as the stage II scripts read them: their clips, the
camera each was drawn from, and the network input of their pictures. Shared by train_keypoints.py,
train_video.py, train_lifter.py and train_landmarks.py, so that none of them imports another for it."""
import glob
import math
import os
import sys

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from model import IMAGENET_MEAN, IMAGENET_STD  # noqa: E402
from smpl import axis_angle_to_matrix  # noqa: E402
from train_prior import rot6d  # noqa: E402


def load_views(folder, size=0, images=True):
    """The clips of a folder; size > 0 shrinks the crops to size x size (area average, so a crop drawn at 128 and
    shrunk to 64 is the same picture as one drawn at 64, up to the drawing's own filtering). Without images, each
    view's picture is None (the labels alone load in seconds)."""
    files = sorted(glob.glob(os.path.join(folder, "*.npz")))
    if not files:
        sys.exit(f"synth_views: no .npz clips in {folder}")
    views = []
    for f in files:
        d = np.load(f)
        T = d["poses"].shape[0]
        img = torch.tensor(d["images"][..., ::-1].copy()).permute(0, 3, 1, 2).contiguous() if images else None  # RGB
        if img is not None and size and img.shape[-1] != size:
            if img.shape[-1] < size:
                sys.exit(f"synth_views: {f} has {img.shape[-1]}-pixel crops, fewer than --image {size}")
            img = torch.nn.functional.interpolate(img.float(), size=(size, size), mode="area").round().to(torch.uint8)
        R = axis_angle_to_matrix(torch.tensor(d["poses"], dtype=torch.float32).reshape(T, 24, 3))
        tr = torch.tensor(d["trans"], dtype=torch.float32)
        betas = torch.tensor(d["betas"], dtype=torch.float32)[:10]
        target = torch.cat([tr - tr[0], rot6d(R).reshape(T, 144), betas.expand(T, 10)], 1)
        conf = torch.tensor(d["conf"], dtype=torch.float32) if "conf" in d.files else torch.ones(T, 24)
        # `vmp synth` clips say where their camera looked from (other datasets need not): the world's up in them.
        camera = camera_from_world(*(float(d[k]) for k in ("yaw_deg", "pitch_deg", "roll_deg"))) \
            if all(k in d.files for k in ("yaw_deg", "pitch_deg", "roll_deg")) else None
        # Pictures stay uint8 until a batch needs them: 8000 views of 8 frames at 128x128 are 3 GB so, 12 GB as floats.
        views.append((img, target, torch.tensor(d["joints_2d"], dtype=torch.float32), conf, camera))
    return views


def camera_from_world(yaw_deg, pitch_deg, roll_deg):
    """The rotation `vmp synth` turned the world (y up) into its camera frame (y down) with
    (vmp/capture/synthetic_views.cpp): diag(1, -1, -1) Rz(roll) Rx(pitch) Ry(yaw)."""
    def about(axis, degrees):  # axis 0, 1, 2: x, y, z
        return axis_angle_to_matrix(torch.eye(3)[axis] * math.radians(degrees))

    return torch.diag(torch.tensor([1.0, -1.0, -1.0])) @ about(2, roll_deg) @ about(0, pitch_deg) @ about(1, yaw_deg)


def normalized(img):
    """uint8 RGB [..., 3, S, S] -> the float input HRNet was made for (ImageNet mean and deviation)."""
    return (img.float() / 255 - IMAGENET_MEAN) / IMAGENET_STD
