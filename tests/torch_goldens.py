#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Golden data from PyTorch for vmp's cross-checks: writes one safetensors file per case with the
weights (PyTorch state_dict names), the inputs and PyTorch's outputs.

  encoder_layer OUT.safetensors   nn.TransformerEncoderLayer (post-norm, GELU, dropout 0), seq-first as
                                  ACTOR uses it; vmp's batch-major input is x.transpose(0, 1).
"""
import json
import os
import sys

import numpy as np
import torch

# The reference model: vmp/reference in the source tree; PREFIX/share/vmp/reference when installed
# (this script is installed in PREFIX/share/vmp/bench, where vmp_bench verifies its stage entries).
for _ref in (os.path.join("..", "vmp", "reference"), os.path.join("..", "reference")):
    _ref = os.path.join(os.path.dirname(os.path.abspath(__file__)), _ref)
    if os.path.isdir(_ref):
        sys.path.insert(0, _ref)
        break
import safetensors_io  # noqa: E402



def metrics(out):
    """vmp/reference/metrics.py on seeded random joints, a pred that is an exact similarity transform of
    gt (PA-MPJPE 0), and a mirrored one (the reflection fix must not undo the mirror)."""
    import metrics as m

    torch.manual_seed(11)
    T, J = 9, 14
    gt = torch.randn(T, J, 3, dtype=torch.float64)
    pred = gt + 0.1 * torch.randn(T, J, 3, dtype=torch.float64)
    a = torch.randn(3, 3, dtype=torch.float64)
    q, _ = torch.linalg.qr(a)
    if torch.det(q) < 0:
        q[:, 0] = -q[:, 0]
    similar = 1.7 * gt @ q.T + torch.tensor([0.3, -2.0, 5.0], dtype=torch.float64)
    mirrored = gt * torch.tensor([-1.0, 1.0, 1.0], dtype=torch.float64)
    samples = torch.randn(5, 4, J, 3, dtype=torch.float64)
    f = lambda x: torch.tensor([float(x)])  # noqa: E731
    tensors = {
        "gt": gt.float(), "pred": pred.float(), "similar": similar.float(), "mirrored": mirrored.float(),
        "samples": samples.float(),
        "mpjpe": f(m.mpjpe(pred.float().double(), gt.float().double(), root=(2, 3))),
        "pa_mpjpe": f(m.pa_mpjpe(pred.float().double(), gt.float().double())),
        "pa_similar": f(m.pa_mpjpe(similar.float().double(), gt.float().double())),
        "pa_mirrored": f(m.pa_mpjpe(mirrored.float().double(), gt.float().double())),
        "accel_error": f(m.accel_error(pred.float().double(), gt.float().double())),
        "accel": f(m.accel(pred.float().double())),
        "apd": f(m.apd(samples.float().double())),
    }
    safetensors_io.save(out, tensors, {})


def encoder_layer(out):
    torch.manual_seed(7)
    B, T, C, H, F = 3, 11, 32, 4, 48
    layer = torch.nn.TransformerEncoderLayer(C, H, F, dropout=0.0, activation="gelu").eval()
    with torch.no_grad():  # non-trivial norms so a gamma/beta mix-up shows
        layer.norm1.weight.uniform_(0.5, 1.5)
        layer.norm1.bias.uniform_(-0.2, 0.2)
        layer.norm2.weight.uniform_(0.5, 1.5)
        layer.norm2.bias.uniform_(-0.2, 0.2)
    x = torch.randn(T, B, C)
    lengths = torch.tensor([T, T - 4, 1])
    padded = torch.arange(T)[None, :] >= lengths[:, None]  # True = ignored, PyTorch's key_padding_mask
    with torch.no_grad():
        y = layer(x, src_key_padding_mask=padded)
    tensors = {f"layer.{k}": v for k, v in layer.state_dict().items()}
    tensors["x"] = x.transpose(0, 1).contiguous()
    tensors["key_padding_mask"] = padded.float()
    tensors["y"] = y.transpose(0, 1).contiguous()
    safetensors_io.save(out, tensors, {"batch": B, "tokens": T, "d_model": C, "heads": H, "ff": F})


def hrnet_small(out):
    """HRNet with every op of W32 (all stages and modules, fuse layers, the head) at width 8 and a 64x64
    input, BN statistics randomised; vmp's tensors are NHWC, so inputs and features are permuted."""
    import hrnet

    torch.manual_seed(3)
    model = hrnet.HRNet(width=8, head=(8, 16, 32, 64)).eval()
    hrnet.randomize_batchnorm(model, seed=4)
    x = torch.randn(2, 3, 64, 64)
    with torch.no_grad():
        feats = model(x)
    tensors = dict(model.state_dict())
    tensors = {k: v for k, v in tensors.items() if not k.endswith("num_batches_tracked")}
    tensors["images"] = x.permute(0, 2, 3, 1).contiguous()
    for name, f in zip(("f8", "f16", "f32"), feats):
        tensors[name] = f.permute(0, 2, 3, 1).contiguous()
    safetensors_io.save(out, tensors, {"batch": 2, "height": 64, "width": 8})


def hrnet_macs(out, width="32", size="224"):
    """Multiply-accumulates of every Conv2d of vmp/reference/hrnet.py on one size x size image, counted
    by forward hooks (output elements x input channels per group x kernel area)."""
    import hrnet

    width, size = int(width), int(size)
    head = tuple(width * k for k in (1, 2, 4, 8))
    model = hrnet.HRNet(width=width, head=head).eval()
    macs = [0]

    def count(conv, inputs, output):
        macs[0] += output.numel() * (conv.in_channels // conv.groups) * conv.kernel_size[0] * conv.kernel_size[1]

    for m in model.modules():
        if isinstance(m, torch.nn.Conv2d):
            m.register_forward_hook(count)
    with torch.no_grad():
        model(torch.zeros(1, 3, size, size))
    safetensors_io.save(out, {"macs": torch.tensor([float(macs[0])])}, {"width": str(width)})


def smpl(out):
    """A random body with SMPL's shapes (rows of J_regressor and weights sum to 1), 6D poses in the
    ACTOR convention, betas and translations; the forward pass in float64."""
    import smpl as smpl_ref

    g = torch.Generator().manual_seed(11)
    V, S, B = 6890, 10, 5
    body = {
        "v_template": (torch.rand(V, 3, generator=g) - 0.5) * torch.tensor([0.6, 1.7, 0.3]),
        "shapedirs": (torch.rand(V, 3, S, generator=g) - 0.5) * 0.04,
        "posedirs": (torch.rand(V, 3, 207, generator=g) - 0.5) * 0.004,
        "J_regressor": torch.rand(24, V, generator=g) ** 8,
        "weights": torch.rand(V, 24, generator=g) ** 4,
        "parents": torch.tensor([-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21]),
    }
    body["J_regressor"] /= body["J_regressor"].sum(1, keepdim=True)
    body["weights"] /= body["weights"].sum(1, keepdim=True)
    d6 = torch.randn(B, 24, 6, generator=g)
    betas = torch.randn(B, S, generator=g)
    trans = torch.randn(B, 3, generator=g)
    dbody = {k: (v.double() if v.is_floating_point() else v) for k, v in body.items()}
    verts, joints = smpl_ref.smpl_forward(dbody, smpl_ref.rot6d_to_matrix(d6.double()), betas.double(), trans.double())
    tensors = {k: v.float() for k, v in body.items() if k != "parents"}
    tensors["parents"] = body["parents"].to(torch.int32)
    tensors.update({"rot6d": d6, "betas": betas, "trans": trans, "verts": verts.float(), "joints": joints.float()})
    safetensors_io.save(out, tensors, {"frames": B, "vertices": V, "betas": S})


def smpl_on_body(out, body_path):
    """SMPL on a given SMPL-format body file (vmp's synthetic body): random 6D poses, betas and
    translations, the forward pass in float64."""
    import numpy as np
    import smpl as smpl_ref

    arrays, _ = safetensors_io.load(body_path)
    kt = arrays["kintree_table"].astype(np.int64)
    parents = kt[0].copy()
    parents[0] = -1
    body = {k: torch.from_numpy(arrays[k].astype(np.float64)) for k in
            ("v_template", "shapedirs", "posedirs", "J_regressor", "weights")}
    body["parents"] = torch.from_numpy(parents)
    g = torch.Generator().manual_seed(12)
    B, S = 4, body["shapedirs"].shape[2]
    d6 = torch.randn(B, 24, 6, generator=g) * 0.5 + torch.tensor([1.0, 0, 0, 0, 1, 0])  # near the rest pose
    betas = torch.randn(B, S, generator=g)
    trans = torch.randn(B, 3, generator=g)
    verts, joints = smpl_ref.smpl_forward(body, smpl_ref.rot6d_to_matrix(d6.double()), betas.double(), trans.double())
    safetensors_io.save(out, {"rot6d": d6, "betas": betas, "trans": trans, "verts": verts.float(), "joints": joints.float()},
                        {"frames": B})


def trained(module, path):
    """The module with the weights of a trained stage file (e.g. the shipped prior's), and the config
    in its metadata."""
    tensors, meta = safetensors_io.load(path)
    cfg = json.loads(meta["config"])
    m = module(cfg).eval()
    m.load_state_dict({k: torch.tensor(np.array(v)) for k, v in tensors.items()})
    return m, cfg


def motion_encoder(out, config="tiny", seed="1"):
    """The motion encoder with fresh random weights and inputs (seeded), clips of different lengths; or,
    with config a model folder, its trained weights on two clips of its window (the second shorter)."""
    import model

    seed = int(seed)
    torch.manual_seed(seed)
    if os.path.isdir(config):
        enc, cfg = trained(model.MotionEncoder, os.path.join(config, "motion_encoder.safetensors"))
        cfg = {k: v for k, v in cfg.items() if k != "trained" and k != "terms"}
        B, T = 2, cfg["frames"]
    else:
        cfg = model.TINY if config == "tiny" else model.BASE
        enc = model.MotionEncoder(cfg).eval()
        model.randomize(enc, seed)
        B, T = (3, 11) if config == "tiny" else (1, 16)
    x = torch.randn(B, T, cfg["features"])
    lengths = torch.tensor([T, max(1, T - 4), 1][:B])
    valid = torch.arange(T)[None, :] < lengths[:, None]
    with torch.no_grad():
        mu, logvar = enc(x, valid)
    key_padding = torch.cat([torch.zeros(B, 2), (~valid).float()], 1)  # 1 = ignored, for vmp's graph
    model.export(enc, out, {**cfg, "batch": B, "frames": T, "seed": seed},
                 {"x": x, "key_padding": key_padding, "mu": mu, "logvar": logvar})


def motion_generator(out, config="tiny", seed="1"):
    """The generator with fresh random weights (AdaIN affines randomised too) and latents; or, with
    config a model folder, its trained weights on two latents (the second clip shorter)."""
    import model

    seed = int(seed)
    torch.manual_seed(seed)
    if os.path.isdir(config):
        gen, cfg = trained(model.MotionGenerator, os.path.join(config, "motion_generator.safetensors"))
        cfg = {k: v for k, v in cfg.items() if k != "trained" and k != "terms"}
        B, T = 2, cfg["frames"]
    else:
        cfg = dict(model.TINY if config == "tiny" else model.BASE)
        if config == "tiny":
            cfg["mapping_layers"] = 3
        gen = model.MotionGenerator(cfg).eval()
        model.randomize(gen, seed)
        with torch.no_grad():  # StyleGAN's own init for the mapping: W ~ N(0, 1) / lr, stored
            g = torch.Generator().manual_seed(seed + 1)
            for i in range(cfg.get("mapping_layers", 8)):
                fc = getattr(gen.mapping, f"fc{i}")
                fc.weight.copy_(torch.randn(fc.weight.shape, generator=g) / 0.01)
                fc.bias.copy_(torch.randn(fc.bias.shape, generator=g) * 10.0)  # used as bias * lr
        B, T = (3, 9) if config == "tiny" else (1, 16)
    z = torch.randn(B, cfg["d_model"])
    lengths = torch.tensor([T, max(1, T - 3), 1][:B])
    valid = torch.arange(T)[None, :] < lengths[:, None]
    with torch.no_grad():
        w, raw = gen.raw(z, valid)
        motion = model.finish_motion(raw, valid)
    model.export(gen, out, {**cfg, "batch": B, "frames": T, "seed": seed},
                 {"z": z, "valid": valid.float(), "key_padding": (~valid).float(), "w": w, "raw": raw,
                  "motion": motion})


def ste_block(out, seed="1"):
    """One STE block (parallel mode) with random weights on a batch of 2 clips, the second padded."""
    import model

    seed = int(seed)
    torch.manual_seed(seed)
    B, T, N, C, H = 2, 5, 7, 32, 4
    block = model.STEBlock(C, H).eval()
    model.randomize(block, seed)
    with torch.no_grad():
        for norm in (block.norm1, block.norm2):
            norm.weight.uniform_(0.5, 1.5)
    x = torch.randn(B * T, N, C)
    valid = torch.arange(T)[None, :] < torch.tensor([T, 3])[:, None]
    with torch.no_grad():
        y = block(x, T, valid)
    model.export(block, out, {"batch": B, "frames": T, "tokens": N, "d_model": C, "heads": H, "seed": seed},
                 {"x": x, "key_padding": (~valid).float(), "y": y})


def landmark_inputs(B, T, L):
    """Random landmark features [B, T, L * 6] (model.landmark_features' layout) in the ranges BlazePose gives."""
    uv = torch.rand(B, T, L, 2) * 2 - 1
    world = torch.randn(B, T, L, 3) * 0.4
    return torch.cat([uv, world, torch.rand(B, T, L, 1)], -1).flatten(2)


def video_encoder(out, seed="1", config="tiny"):
    """The video encoder with random weights and BN statistics: tiny (every op of the base one), two
    clips of 4 frames, the second with 2 valid frames; keypoints (the keypoint lifter, tiny sizes) or
    landmarks (the landmark lifter, tiny sizes, features in BlazePose's ranges), the same clips; or base,
    one full clip of 4 frames; or, with
    config a model folder, its trained weights on two clips of its window (the second shorter) of
    pictures with the value range of real ones (ImageNet-normalised uniform pixels)."""
    import hrnet
    import model

    seed = int(seed)
    torch.manual_seed(seed)
    if os.path.isdir(config):
        enc, cfg = trained(model.video_encoder, os.path.join(config, "video_encoder.safetensors"))
        cfg = {k: v for k, v in cfg.items() if k != "trained"}
        B, T = 2, cfg["max_frames"]
        if cfg.get("kind") == "landmarks":  # features in their ranges: box coordinates, metres, visibility
            images = landmark_inputs(B, T, cfg["landmarks"])
        else:
            S = cfg["image"]
            images = (torch.rand(B, T, 3, S, S) - model.IMAGENET_MEAN) / model.IMAGENET_STD
    elif config == "landmarks":
        # The landmark lifter (model.LandmarkVideoEncoder) at the tiny sizes: no backbone.
        cfg = dict(model.VIDEO_LANDMARKS, d_model=32, blocks=2, max_frames=8)
        enc = model.video_encoder(cfg).eval()
        model.randomize(enc, seed)
        B, T = 2, 4
        images = landmark_inputs(B, T, cfg["landmarks"])
    else:
        # "keypoints": the keypoint lifter (model.KeypointVideoEncoder) at the tiny sizes.
        cfg = {"tiny": model.VIDEO_TINY, "base": model.VIDEO_BASE,
               "keypoints": dict(model.VIDEO_KEYPOINTS, d_model=32, blocks=2, max_frames=8)}[config]
        enc = model.video_encoder(cfg).eval()
        backbone = {k: v.clone() for k, v in enc.backbone.state_dict().items()}
        model.randomize(enc, seed)  # everything but the backbone, which keeps PyTorch's conv init
        enc.backbone.load_state_dict(backbone)
        hrnet.randomize_batchnorm(enc.backbone, seed + 1)
        with torch.no_grad():
            for m in enc.modules():
                if isinstance(m, torch.nn.LayerNorm):
                    m.weight.uniform_(0.5, 1.5)
        B, T, S = (1, 4, cfg["image"]) if config == "base" else (2, 4, cfg["image"])
        images = torch.randn(B, T, 3, S, S)
    valid = torch.arange(T)[None, :] < torch.tensor([T, max(1, T // 2)][:B])[:, None]
    with torch.no_grad():
        mu, logvar, cam, e, orient = enc(images, valid)
        # A motion (random, as the generator's raw output can be) turned into the camera frame by orient.
        motion = torch.randn(B, T, 157) * valid[..., None]
        turned = model.to_camera(motion, orient, valid)
    tensors = {k: v for k, v in enc.state_dict().items() if not k.endswith("num_batches_tracked")}
    frames = images.flatten(0, 1)
    tensors.update({"images": frames.permute(0, 2, 3, 1).contiguous() if frames.dim() == 4 else frames, "valid": valid.float(),
                    "key_padding": (~valid).float(), "mu": mu, "logvar": logvar, "cam": cam, "e": e, "orient": orient,
                    "motion": motion, "motion_in_camera": turned})
    safetensors_io.save(out, tensors, {"config": json.dumps({**cfg, "batch": B, "frames": T, "seed": seed})})


def capture_window(out, folder, seed="1"):
    """A landmark capture model folder's lifter and generator on one window of random landmark features (its
    full length, features in BlazePose's ranges), as vmp::capture_detail::capture_window runs it: rows
    [T, 157 + 3] of the camera-frame motion and the camera, once as the lifter is and once averaged with the
    window's mirror image (train_landmarks.window_in_camera)."""
    import model
    from train_landmarks import window_in_camera
    from train_video import load_generator

    torch.manual_seed(int(seed))
    enc, cfg = trained(model.video_encoder, os.path.join(folder, "video_encoder.safetensors"))
    gen = load_generator(folder)[0]
    T = cfg["max_frames"]
    features = landmark_inputs(1, T, cfg["landmarks"])
    valid = torch.ones(1, T, dtype=torch.bool)
    with torch.no_grad():
        rows = {name: torch.cat(window_in_camera(enc, gen, features, valid, mirror), -1)[0]
                for name, mirror in (("rows", False), ("rows_mirror_average", True))}
    safetensors_io.save(out, {"features": features[0], **rows}, {"config": json.dumps({"frames": T, "seed": int(seed)})})


def capture_window_fit(out, folder, seed, body_path):
    """capture_window with the fit to the image points (vmp::fit_image_points, fit_landmarks.gauss_newton_fit, 2
    steps) on one window whose image points are the lifter's own decoded points, projected by its camera, plus
    noise (the world points and visibility random): rows as capture_window's, once as the lifter is and once
    averaged with the mirror image, along the folder's fit directions; and once along every latent axis. The
    body is the file the test wrote (the model's stand-in body)."""
    import model
    from fit_landmarks import BODY_POINTS, gauss_newton_fit, load_directions
    import body_landmarks
    from smpl import rot6d_to_matrix
    from train_landmarks import window_in_camera
    from train_prior import Body
    from train_video import load_generator

    torch.manual_seed(int(seed))
    enc, cfg = trained(model.video_encoder, os.path.join(folder, "video_encoder.safetensors"))
    gen = load_generator(folder)[0]
    body = Body(body_path)
    T = cfg["max_frames"]
    features = landmark_inputs(1, T, cfg["landmarks"])
    valid = torch.ones(1, T, dtype=torch.bool)
    with torch.no_grad():
        mu, _, cam, _, orient = enc(features, valid)
        motion = model.to_camera(gen(mu, valid)[0], orient, valid)
        R = rot6d_to_matrix(motion[..., 3:147].reshape(T, 24, 6))
        P = body_landmarks.landmarks_3d(body, R, motion[0, :, 147:147 + body.S])
        cam = cam.reshape(T, 3)
        box = cam[:, None, :1] * (P[..., :2] + cam[:, None, 1:]) + 0.02 * torch.randn(T, 33, 2)
        f = features.reshape(T, 33, 6).clone()
        f[:, BODY_POINTS, :2] = box[:, BODY_POINTS]
        features = f.reshape(1, T, -1)
        # The latent moves along the folder's fit directions where it has them (as vmp::Model loads them), and
        # once along every axis (ImagePointFitOptions::every_axis).
        path = os.path.join(folder, "fit_directions.safetensors")
        directions = load_directions(path) if os.path.exists(path) else None
        fit = gauss_newton_fit(gen, body, iterations=2, directions=directions)
        rows = {name: torch.cat(window_in_camera(enc, gen, features, valid, mirror, fit), -1)[0]
                for name, mirror in (("rows", False), ("rows_mirror_average", True))}
        every_axis = gauss_newton_fit(gen, body, iterations=2)
        rows["rows_every_axis"] = torch.cat(window_in_camera(enc, gen, features, valid, False, every_axis), -1)[0]
    safetensors_io.save(out, {"features": features[0], **rows}, {"config": json.dumps({"frames": T, "seed": int(seed)})})


def motion_window_fit(out, folder, seed, body_path, clip_path):
    """The prior's latent fitted to a motion (vmp::fit_motion_latents, fit_motion.gauss_newton_motion_fit, one
    step): two windows of a real clip (the second 19 frames of the window, padded), at canonical heading, with
    rotation noise, from the encoder's mean; along the folder's fit directions and once along every axis; and two
    steps along the directions with the Jacobian of the first kept for the second by Broyden's update. The body
    is the file the test wrote (the model's stand-in body)."""
    from fit_motion import gauss_newton_motion_fit
    from smpl import axis_angle_to_matrix
    from train_prior import Body, canonical, rot6d
    from train_video import load_generator, prior_encoder

    torch.manual_seed(int(seed))
    enc, gen = prior_encoder(folder), load_generator(folder)[0]
    body = Body(body_path)
    T = enc.cfg["frames"]
    d = np.load(clip_path)
    poses, trans = torch.tensor(d["poses"]).float(), torch.tensor(d["trans"]).float()
    betas = torch.tensor(d["betas"]).float()[:10]
    lengths = [T, 19]
    windows = []
    for start, length in zip((0, 40), lengths):
        R = axis_angle_to_matrix(poses[start:start + length].reshape(-1, 24, 3))
        R = axis_angle_to_matrix(0.05 * torch.randn(length * 24, 3)).reshape(length, 24, 3, 3) @ R
        R, tr = canonical(R, trans[start:start + length] - trans[start])
        w = torch.cat([tr, rot6d(R).reshape(length, 144), betas.expand(length, 10)], 1)
        windows.append(torch.cat([w, torch.zeros(T - length, 157)]))
    target = torch.stack(windows)
    valid = torch.arange(T)[None] < torch.tensor(lengths)[:, None]
    with torch.no_grad():
        mu = enc(target, valid)[0]
    path = os.path.join(folder, "fit_directions.safetensors")
    directions = torch.tensor(np.array(safetensors_io.load(path)[0]["directions"])) if os.path.exists(path) else None
    fitted = gauss_newton_motion_fit(gen, body, target, lengths, mu, directions, iterations=1)
    every_axis = gauss_newton_motion_fit(gen, body, target, lengths, mu, None, iterations=1)
    broyden = gauss_newton_motion_fit(gen, body, target, lengths, mu, directions, iterations=2, jacobian_every=2)
    safetensors_io.save(out, {"target": target.reshape(-1, 157), "lengths": torch.tensor(lengths, dtype=torch.float32),
                              "mu": mu, "fitted": fitted, "fitted_every_axis": every_axis,
                              "fitted_broyden": broyden},
                        {"config": json.dumps({"frames": T, "seed": int(seed)})})


if __name__ == "__main__":
    cases = {"encoder_layer": encoder_layer, "metrics": metrics, "hrnet_small": hrnet_small, "smpl": smpl, "smpl_on_body": smpl_on_body,
             "hrnet_macs": hrnet_macs, "motion_encoder": motion_encoder, "motion_generator": motion_generator, "ste_block": ste_block,
             "video_encoder": video_encoder, "capture_window": capture_window,
             "capture_window_fit": capture_window_fit,
             "motion_window_fit": motion_window_fit}
    if len(sys.argv) < 3 or sys.argv[1] not in cases:
        sys.exit(f"usage: {sys.argv[0]} {'|'.join(cases)} OUT.safetensors [INPUT]")
    cases[sys.argv[1]](*sys.argv[2:])
