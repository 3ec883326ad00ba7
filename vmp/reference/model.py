# SPDX-License-Identifier: MIT
"""The VMP model of record in PyTorch, written from docs/MODEL.md (§3, §4, §9 D1-D6).

MotionEncoder (ACTOR's Encoder_TRANSFORMER with one action class, D4): Linear(157 -> d) per frame,
two learned tokens (mu, sigma) before the frames, sinusoidal positions, a post-norm
nn.TransformerEncoder (GELU, eps 1e-5), mu = output token 0, logvar = output token 1; a key-padding
mask hides frames past each clip's length.

Decisions beyond the spec, also in docs (docs/EMBEDDING.md "Model"):
- The positional table is computed in float64 and rounded to float32 (ACTOR computes it in float32;
  the difference is < 1e-6 at these lengths, and float64 is what vmp's C++ side uses).
- Tensors are batch-major [B, T, C] at the module boundary; inside, PyTorch's seq-first layers are
  used as ACTOR uses them (batch_first=False), so no nested-tensor fast path changes the numbers.
"""
import json
import math

import torch
from torch import nn

BASE = {"features": 157, "d_model": 256, "heads": 4, "ff": 1024, "layers": 8, "dropout": 0.1}
TINY = {"features": 157, "d_model": 32, "heads": 4, "ff": 48, "layers": 2, "dropout": 0.1}


def positional_table(length, d):
    p = torch.arange(length, dtype=torch.float64)[:, None]
    div = torch.exp(torch.arange(0, d, 2, dtype=torch.float64) * (-math.log(10000.0) / d))
    pe = torch.zeros(length, d, dtype=torch.float64)
    pe[:, 0::2] = torch.sin(p * div)
    pe[:, 1::2] = torch.cos(p * div)
    return pe.float()


class MotionEncoder(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        d = cfg["d_model"]
        self.cfg = cfg
        self.skel_embedding = nn.Linear(cfg["features"], d)
        self.mu_token = nn.Parameter(torch.randn(d))
        self.sigma_token = nn.Parameter(torch.randn(d))
        layer = nn.TransformerEncoderLayer(d, cfg["heads"], cfg["ff"], cfg["dropout"], activation="gelu")
        self.encoder = nn.TransformerEncoder(layer, cfg["layers"], enable_nested_tensor=False)

    def forward(self, x, valid):
        """x [B, T, features], valid [B, T] bool (True = a real frame) -> mu, logvar [B, d]."""
        B, T, _ = x.shape
        d = self.cfg["d_model"]
        h = self.skel_embedding(x)
        seq = torch.cat([self.mu_token.expand(B, 1, d), self.sigma_token.expand(B, 1, d), h], 1)
        seq = seq + positional_table(T + 2, d)[None]
        keep = torch.cat([torch.ones(B, 2, dtype=torch.bool), valid], 1)
        out = self.encoder(seq.transpose(0, 1), src_key_padding_mask=~keep)
        return out[0], out[1]


def randomize(module, seed):
    """Distinct random values for every parameter (nn.TransformerEncoder copies one layer N times),
    and non-trivial norms, so that a mixed-up layer or parameter cannot go unnoticed."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, p in module.named_parameters():
            if name.endswith("norm1.weight") or name.endswith("norm2.weight") or name.endswith("norm3.weight"):
                p.copy_(torch.rand(p.shape, generator=g) * 0.5 + 0.75)
            elif p.dim() >= 2:
                p.copy_((torch.rand(p.shape, generator=g) * 2 - 1) * (3.0 / p.shape[1]) ** 0.5)
            else:
                p.copy_(torch.randn(p.shape, generator=g) * 0.1)


def export(module, path, config, extra=None, half=False):
    """The module's state_dict (+ extra tensors) to safetensors, the config as JSON in __metadata__; with
    half, its floating-point tensors as float16 (the engine widens them to float32 as it loads)."""
    import safetensors_io

    tensors = {k: v.half() if half and v.is_floating_point() else v
               for k, v in module.state_dict().items() if not k.endswith("num_batches_tracked")}
    tensors.update(extra or {})
    safetensors_io.save(path, tensors, {"config": json.dumps(config)})


def load_exported(module, path):
    """export's file back into a module of the same shape (every tensor, strictly); the config it was saved with."""
    import numpy as np
    import safetensors_io

    tensors, meta = safetensors_io.load(path)
    module.load_state_dict({k: torch.tensor(np.array(v)) for k, v in tensors.items()}, strict=True)
    return json.loads(meta["config"])


class FullyConnected(nn.Module):
    """StyleGAN2-ADA's FullyConnectedLayer with lrelu: W ~ N(0,1)/lr stored, used as W*lr/sqrt(in)."""

    def __init__(self, i, o, lr=0.01):
        super().__init__()
        self.weight = nn.Parameter(torch.randn(o, i) / lr)
        self.bias = nn.Parameter(torch.zeros(o))
        self.weight_gain, self.bias_gain = lr / math.sqrt(i), lr

    def forward(self, x):
        y = x @ (self.weight * self.weight_gain).t() + self.bias * self.bias_gain
        return torch.nn.functional.leaky_relu(y, 0.2) * math.sqrt(2)


class Mapping(nn.Module):
    def __init__(self, d, layers=8, lr=0.01):
        super().__init__()
        for i in range(layers):
            setattr(self, f"fc{i}", FullyConnected(d, d, lr))
        self.layers = layers

    def forward(self, z):
        x = z * (z.square().mean(dim=1, keepdim=True) + 1e-8).rsqrt()  # normalize_2nd_moment
        for i in range(self.layers):
            x = getattr(self, f"fc{i}")(x)
        return x


class AdaLN(nn.Module):
    """Affine-free LayerNorm per token, modulated by w: x_hat (1 + gamma(w)) + beta(w) (D6)."""

    def __init__(self, d, eps=1e-5):
        super().__init__()
        self.affine = nn.Linear(d, 2 * d)
        nn.init.zeros_(self.affine.weight)  # identity at init, as D6 says (tests randomise it)
        nn.init.zeros_(self.affine.bias)
        self.d, self.eps = d, eps

    def forward(self, x, w):
        gamma, beta = self.affine(w).chunk(2, dim=-1)
        return torch.nn.functional.layer_norm(x, (self.d,), eps=self.eps) * (1 + gamma[None]) + beta[None]


class GeneratorLayer(nn.Module):
    """ACTOR's post-norm decoder layer with its three norms AdaIN-modulated by w (§4.3)."""

    def __init__(self, cfg):
        super().__init__()
        d = cfg["d_model"]
        self.self_attn = nn.MultiheadAttention(d, cfg["heads"], dropout=cfg["dropout"])
        self.multihead_attn = nn.MultiheadAttention(d, cfg["heads"], dropout=cfg["dropout"])
        self.linear1 = nn.Linear(d, cfg["ff"])
        self.linear2 = nn.Linear(cfg["ff"], d)
        self.norm1, self.norm2, self.norm3 = AdaLN(d), AdaLN(d), AdaLN(d)

    def forward(self, x, memory, w, padded):
        x = self.norm1(x + self.self_attn(x, x, x, key_padding_mask=padded, need_weights=False)[0], w)
        x = self.norm2(x + self.multihead_attn(x, memory, memory, need_weights=False)[0], w)
        ff = self.linear2(torch.nn.functional.gelu(self.linear1(x)))
        return self.norm3(x + ff, w)


class MotionGenerator(nn.Module):
    """The VMP generator: mapping z -> w, T time queries (zeros + positions) through AdaIN decoder
    layers cross-attending to w as one memory token, Linear(d -> features); padded frames are zero and
    betas (the last 10 features) are averaged over each clip's valid frames (D2)."""

    def __init__(self, cfg):
        super().__init__()
        d = cfg["d_model"]
        self.cfg = cfg
        self.mapping = Mapping(d, cfg.get("mapping_layers", 8))
        self.layers = nn.ModuleList(GeneratorLayer(cfg) for _ in range(cfg["layers"]))
        self.final = nn.Linear(d, cfg["features"])

    def raw(self, z, valid):
        """Everything but the masking and beta averaging: (w [B, d], output [B, T, features])."""
        B, T = valid.shape
        w = self.mapping(z)
        x = positional_table(T, self.cfg["d_model"])[:, None].expand(T, B, -1)
        for layer in self.layers:
            x = layer(x, w[None], w, ~valid)
        return w, self.final(x).transpose(0, 1)

    def forward(self, z, valid):
        w, out = self.raw(z, valid)
        return finish_motion(out, valid), w


def finish_motion(out, valid, betas=10):
    """Zero the padded frames; every valid frame gets the clip's mean betas (the last features)."""
    m = valid[..., None].to(out.dtype)
    out = out * m
    mean_betas = (out[..., -betas:] * m).sum(1, keepdim=True) / m.sum(1, keepdim=True).clamp(min=1)
    return torch.cat([out[..., :-betas], mean_betas.expand_as(out[..., -betas:]) * m], -1)


class STEAttention(nn.Module):
    """MAED's spatial-temporal attention in "parallel" mode (docs/MODEL.md §5): one shared qkv; spatial
    attention over the N tokens of each frame, temporal attention over the T frames of each token;
    a learned per-frame, per-channel gate (ts_attn, interleaved outputs 2c+k, k = 0 spatial, 1 temporal)
    mixes them; then proj. x is [B*T, N, C] with the frames of a clip contiguous. `valid` [B, T] (True =
    a real frame) masks padded frames as temporal keys (MAED itself has no padding)."""

    def __init__(self, d, heads):
        super().__init__()
        self.qkv = nn.Linear(d, 3 * d)
        self.ts_attn = nn.Linear(2 * d, 2 * d)
        self.proj = nn.Linear(d, d)
        self.heads, self.scale = heads, (d // heads) ** -0.5

    def forward(self, x, T, valid=None):
        BT, N, C = x.shape
        H, dh = self.heads, C // self.heads
        q, k, v = self.qkv(x).reshape(BT, N, 3, H, dh).permute(2, 0, 3, 1, 4)  # each [BT, H, N, dh]
        a = ((q @ k.transpose(-2, -1)) * self.scale).softmax(-1)
        xs = (a @ v).transpose(1, 2).reshape(BT, N, C)
        qt, kt, vt = (t.reshape(-1, T, H, N, dh).permute(0, 2, 3, 1, 4) for t in (q, k, v))  # [B, H, N, T, dh]
        at = (qt @ kt.transpose(-2, -1)) * self.scale
        if valid is not None:
            at = at.masked_fill(~valid[:, None, None, None, :], float("-inf"))
        xt = (at.softmax(-1) @ vt).permute(0, 3, 2, 1, 4).reshape(BT, N, C)  # back to [B, T, N, H, dh]
        alpha = self.ts_attn(torch.cat([xs, xt], -1).mean(1)).reshape(BT, C, 2).softmax(-1)
        return self.proj(xt * alpha[:, None, :, 1] + xs * alpha[:, None, :, 0])


class STEBlock(nn.Module):
    """Pre-norm block (LayerNorm eps 1e-6): x + attn(norm1(x)); x + mlp(norm2(x)), MLP 4x with GELU."""

    def __init__(self, d, heads, mlp_ratio=4):
        super().__init__()
        self.norm1 = nn.LayerNorm(d, eps=1e-6)
        self.attn = STEAttention(d, heads)
        self.norm2 = nn.LayerNorm(d, eps=1e-6)
        self.mlp = nn.Sequential()
        self.mlp.fc1 = nn.Linear(d, d * mlp_ratio)
        self.mlp.act = nn.GELU()
        self.mlp.fc2 = nn.Linear(d * mlp_ratio, d)

    def forward(self, x, T, valid=None):
        x = x + self.attn(self.norm1(x), T, valid)
        return x + self.mlp(self.norm2(x))


# The camera rotation of a person facing a level camera: the prior's y-up, +z-facing frame seen from a
# camera whose x is right, y down and z forward (the rows of diag(1, -1, -1), docs/MODEL.md D11).
FRONT_6D = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0]

# ImageNet's per-channel mean and deviation (RGB), which HRNet's input is normalised by (kernels/image.h).
IMAGENET_MEAN = torch.tensor([0.485, 0.456, 0.406]).view(3, 1, 1)
IMAGENET_STD = torch.tensor([0.229, 0.224, 0.225]).view(3, 1, 1)

VIDEO_BASE = {"width": 32, "head": [32, 64, 128, 256], "d_model": 256, "heads": 8, "blocks": 4, "max_frames": 16,
              "image": 224}
VIDEO_TINY = {"width": 8, "head": [8, 16, 32, 64], "d_model": 32, "heads": 4, "blocks": 2, "max_frames": 8, "image": 64}


def add_token_stack(m, cfg, levels, positions):
    """What both video encoders have after their tokens: the cls token, the level, position and time
    embeddings, the STE blocks, the final LayerNorm and the heads (mu, logvar, cam, orient; orient's bias at
    the frontal view, FRONT_6D), as attributes of m."""
    d = cfg["d_model"]
    # ViT's scale for the class token (0.02): at unit scale its constant dominates the residual stream it
    # shares with the image tokens, and a stage II run so started learnt the same embedding for every
    # clip (the mean motion; 0.04 apart across clips after LayerNorm).
    m.cls_token = nn.Parameter(torch.randn(d) * 0.02)
    m.level_embed = nn.Parameter(torch.randn(levels, d) * 0.02)
    m.pos_embed = nn.Parameter(torch.randn(positions, d) * 0.02)
    m.temp_embed = nn.Parameter(torch.randn(cfg["max_frames"], d) * 0.02)
    m.blocks = nn.ModuleList(STEBlock(d, cfg["heads"]) for _ in range(cfg["blocks"]))
    m.norm = nn.LayerNorm(d, eps=1e-6)
    m.mu = nn.Linear(d, d)
    m.logvar = nn.Linear(d, d)
    m.cam = nn.Linear(d, 3)
    m.orient = nn.Linear(d, 6)
    with torch.no_grad():
        m.orient.bias.copy_(torch.tensor(FRONT_6D))


def token_stack_outputs(m, x, valid):
    """x [B*T, N, d] (cls first, embeddings added) through m's STE blocks and heads: (mu, logvar, cam, e, orient)."""
    B, T = valid.shape
    for block in m.blocks:
        x = block(x, T, valid)
    e = m.norm(x[:, 0])
    w = valid.reshape(B, T, 1).to(e.dtype)
    e_mean = (e.reshape(B, T, -1) * w).sum(1) / w.sum(1)
    return m.mu(e_mean), m.logvar(e_mean), m.cam(e), e, m.orient(e_mean)


class VideoEncoder(nn.Module):
    """Frames -> (mu, logvar) of the clip and a per-frame camera (docs/MODEL.md §6.5, D7-D8).

    HRNet's head features at 1/8, 1/16, 1/32 are each pooled to 7x7 (adaptive average) and projected
    by a 1x1 convolution (with bias) to d; with a learned cls token in front that makes 148 tokens a
    frame. Learned embeddings are added: cls gets temp_embed[t]; token 1 + 49 l + p gets
    level_embed[l] + pos_embed[p] + temp_embed[t]. STE blocks (parallel mode) follow; the per-frame
    embedding is e_t = LayerNorm(cls_t) (eps 1e-6); mu and logvar come from e averaged over the clip's
    valid frames; cam_t = Linear(d, 3)(e_t) (the fixed mean camera of D8 lives in its bias); orient =
    Linear(d, 6)(e_mean) is the clip's camera rotation in 6D (D11: the prior's canonical, y-up frame seen
    from the camera; to_camera applies it), its bias starting at the frontal view, FRONT_6D.
    Images are [B, T, 3, H, W], normalised RGB; valid [B, T] bool.
    Returns (mu, logvar, cam [B*T, 3], e [B*T, d], orient [B, 6]).
    """

    def __init__(self, cfg):
        super().__init__()
        import hrnet

        d = cfg["d_model"]
        self.cfg = cfg
        self.backbone = hrnet.HRNet(width=cfg["width"], head=tuple(cfg["head"]))
        self.proj = nn.ModuleList(nn.Conv2d(cfg["head"][i + 1] * 4, d, 1) for i in range(3))
        add_token_stack(self, cfg, levels=3, positions=49)

    def forward(self, images, valid):
        B, T = valid.shape
        d = self.cfg["d_model"]
        feats = self.backbone(images.flatten(0, 1))
        tokens = [self.cls_token.expand(B * T, 1, d)]
        for proj, f in zip(self.proj, feats):
            tokens.append(proj(torch.nn.functional.adaptive_avg_pool2d(f, 7)).flatten(2).transpose(1, 2))
        x = torch.cat(tokens, 1)
        emb = torch.cat([torch.zeros(1, d), (self.level_embed[:, None] + self.pos_embed[None]).reshape(147, d)])
        x = x + emb[None] + self.temp_embed[:T].repeat(B, 1)[:, None]
        return token_stack_outputs(self, x, valid)


class KeypointHead(nn.Module):
    """HRNetV2's pose head: the four branches of stage 4 brought to the 1/4 branch's size (bilinear) and
    concatenated (15 w channels), a 1x1 convolution, BatchNorm and ReLU, then one map per joint. At the widths
    that train on this machine (w = 8) the 1/4 branch alone has 8 channels, too few for 24 sharp maps: a run
    reading it alone stalled at 4.1 px (mean pose 6.3) after 64k frames."""

    NAME = "hrnetv2"

    def __init__(self, width, joints=24):
        super().__init__()
        c = 15 * width
        self.fuse = nn.Sequential(nn.Conv2d(c, c, 1), nn.BatchNorm2d(c), nn.ReLU())
        self.out = nn.Conv2d(c, joints, 1)
        nn.init.normal_(self.out.weight, std=1e-3)
        nn.init.zeros_(self.out.bias)

    def forward(self, branches):
        size = branches[0].shape[-2:]
        up = [branches[0]] + [nn.functional.interpolate(b, size=size, mode="bilinear", align_corners=False)
                              for b in branches[1:]]
        return self.out(self.fuse(torch.cat(up, 1)))


def soft_argmax(maps, beta):
    """Each heatmap's expected cell centre under softmax(beta * map), in crop coordinates [-1, 1] (x right, y
    down): [N, J, H, W] -> [N, J, 2]. Smooth, unlike the peak: at beta 20 the trained keypoints_w8 maps give
    2.69 px on held-out views against 2.70 for the refined peak (train_keypoints.heatmap_joints)."""
    N, J, H, W = maps.shape
    p = (maps.flatten(2) * beta).softmax(-1).reshape(N, J, H, W)
    xs = (torch.arange(W, dtype=maps.dtype) + 0.5) / W * 2 - 1
    ys = (torch.arange(H, dtype=maps.dtype) + 0.5) / H * 2 - 1
    return torch.stack([(p.sum(2) * xs).sum(-1), (p.sum(3) * ys).sum(-1)], -1)


VIDEO_KEYPOINTS = {"kind": "keypoints", "width": 8, "head": [8, 16, 32, 64], "joints": 24, "beta": 20.0,
                   "d_model": 128, "heads": 4, "blocks": 3, "max_frames": 32, "image": 64}


class KeypointVideoEncoder(nn.Module):
    """A video encoder that lifts 2-D keypoints (config kind "keypoints"; docs/TRAINING.md, "Stage II so far"): HRNet's
    stage-4 branches, KeypointHead's heatmaps and their soft_argmax give each frame's 24 joints j in the crop;
    the frame's keypoint token is embed(j_1..23 - j_0, j_0) (Linear 48 -> d, GELU, Linear d -> d). From there
    it is VideoEncoder with one image token instead of 147: a learned cls token in front (2 tokens a frame),
    the embeddings added as VideoEncoder adds them (cls: temp_embed[t]; the keypoint token: level_embed[0] +
    pos_embed[0] + temp_embed[t]), STE blocks, e_t = LayerNorm(cls_t), mu, logvar and orient from e averaged
    over the valid frames, cam_t = Linear(d, 3)(e_t). Same inputs and outputs as VideoEncoder, and in the
    engine the same graph after the keypoints (vmp/model/video_encoder.cpp)."""

    def __init__(self, cfg):
        super().__init__()
        import hrnet

        d, w = cfg["d_model"], cfg["width"]
        self.cfg = cfg
        self.backbone = hrnet.HRNet(width=w, head=tuple(cfg["head"]))
        self.keypoints = KeypointHead(w, cfg["joints"])
        self.embed = nn.Sequential()
        self.embed.fc1 = nn.Linear(2 * cfg["joints"], d)
        self.embed.act = nn.GELU()
        self.embed.fc2 = nn.Linear(d, d)
        add_token_stack(self, cfg, levels=1, positions=1)

    def joints_2d(self, images):
        """[F, 3, S, S] normalised RGB -> the soft_argmax joints [F, J, 2]."""
        return soft_argmax(self.keypoints(self.backbone.branches(images)), self.cfg["beta"])

    def lift(self, j, valid):
        """Joints [B*T, J, 2] of B clips -> (mu, logvar, cam, e, orient) as forward."""
        B, T = valid.shape
        d = self.cfg["d_model"]
        tokens = self.embed(torch.cat([j[:, 1:] - j[:, :1], j[:, :1]], 1).flatten(1))
        x = torch.cat([self.cls_token.expand(B * T, 1, d), tokens[:, None]], 1)
        emb = torch.cat([torch.zeros(1, d), self.level_embed + self.pos_embed])
        x = x + emb[None] + self.temp_embed[:T].repeat(B, 1)[:, None]
        return token_stack_outputs(self, x, valid)

    def forward(self, images, valid):
        return self.lift(self.joints_2d(images.flatten(0, 1)), valid)


LANDMARK_FEATURES = 6  # per BlazePose landmark: u, v in the person's box, world x, y, z (m), visibility

VIDEO_LANDMARKS = {"kind": "landmarks", "landmarks": 33, "d_model": 128, "heads": 4, "blocks": 3, "max_frames": 32}


class LandmarkVideoEncoder(nn.Module):
    """A video encoder that lifts BlazePose GHUM's landmarks (config kind "landmarks"; docs/BLAZEPOSE.md): the
    frame's token is embed(f) (Linear 33*6 -> d, GELU, Linear d -> d) of its landmark features f, per landmark
    (u, v, wx, wy, wz, visibility): u, v the image point in the person's box (landmark_box: [-1, 1] across the
    box, x right, y down), w the world point (metres, hips-centred, camera axes), the visibility in [0, 1].
    From there it is KeypointVideoEncoder's token stack: the same cls token, embeddings, STE blocks and heads,
    so cam_t is a weak-perspective camera in the box. Inputs [B, T, 33*6] and valid [B, T]."""

    def __init__(self, cfg):
        super().__init__()
        d = cfg["d_model"]
        self.cfg = cfg
        self.embed = nn.Sequential()
        self.embed.fc1 = nn.Linear(LANDMARK_FEATURES * cfg["landmarks"], d)
        self.embed.act = nn.GELU()
        self.embed.fc2 = nn.Linear(d, d)
        add_token_stack(self, cfg, levels=1, positions=1)

    def lift(self, features, valid):
        """Features [B*T, 33*6] of B clips -> (mu, logvar, cam, e, orient) as forward."""
        B, T = valid.shape
        d = self.cfg["d_model"]
        x = torch.cat([self.cls_token.expand(B * T, 1, d), self.embed(features)[:, None]], 1)
        emb = torch.cat([torch.zeros(1, d), self.level_embed + self.pos_embed])
        x = x + emb[None] + self.temp_embed[:T].repeat(B, 1)[:, None]
        return token_stack_outputs(self, x, valid)

    def forward(self, features, valid):
        return self.lift(features.flatten(0, 1), valid)


def landmark_box(points, context=1.2):
    """The person's box of BlazePose landmarks [..., 33, 2] (pixels): the square about the points' bounding
    box's centre, `context` times its longer side; returns (centre [..., 2], side [...]). capture_pipeline.cpp
    draws the same box, so that training and capture normalise alike."""
    lo, hi = points.min(-2).values, points.max(-2).values
    return (lo + hi) / 2, (hi - lo).max(-1).values.clamp(min=1e-6) * context


def landmark_features(points, world, visibility, context=1.2):
    """[..., 33, 2] image points, [..., 33, 3] world points, [..., 33] visibility -> features [..., 33*6] in
    LandmarkVideoEncoder's order, and the box (centre, side) they were normalised by."""
    c, side = landmark_box(points, context)
    uv = (points - c[..., None, :]) / side[..., None, None] * 2
    f = torch.cat([uv, world, visibility[..., None]], -1)
    return f.flatten(-2), (c, side)


def video_encoder(cfg):
    """The video encoder a config describes: KeypointVideoEncoder for kind "keypoints", LandmarkVideoEncoder for
    "landmarks", else VideoEncoder."""
    kind = cfg.get("kind")
    return KeypointVideoEncoder(cfg) if kind == "keypoints" else LandmarkVideoEncoder(cfg) if kind == "landmarks" \
        else VideoEncoder(cfg)


def to_camera(motion, orient, valid):
    """The prior's motion [B, T, 157] (canonical heading, y up) as the camera sees it (D11): every valid
    frame's root rotation and translation turned by the clip's rotation R = rot6d_to_matrix(orient[b]);
    joint rotations and betas as they are, padded frames zero. The root's 6D is made a rotation first
    (as the body layer reads it), so the turned 6D is exactly R times what would be posed."""
    from smpl import rot6d_to_matrix

    R = rot6d_to_matrix(orient)[:, None]  # [B, 1, 3, 3]
    root = R @ rot6d_to_matrix(motion[..., 3:9])
    trans = (R @ motion[..., :3, None])[..., 0]
    m = valid[..., None].to(motion.dtype)
    return torch.cat([trans * m, root[..., :2, :].flatten(-2) * m, motion[..., 9:]], -1)
