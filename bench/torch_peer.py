#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""PyTorch CPU peer for vmp_bench: times the same shapes vmp_bench runs, on the CPU, and prints one
JSON object {"entries": {name: {"median_ms", "min_ms", "max_ms"}}, "threads", "torch", "blas"}.

Run by `vmp_bench --torch` with an interpreter that imports torch (Debian's python3-torch runs on
the system /usr/bin/python3). Medians over --repeat runs after 3 warm-ups, torch.set_num_threads =
core count, eval mode, no_grad, dropout 0.
"""
import argparse
import json
import os
import statistics
import time

import sys

import torch

# The reference model: vmp/reference in the source tree, PREFIX/share/vmp/reference when installed.
for _ref in (os.path.join("..", "vmp", "reference"), os.path.join("..", "reference")):
    _ref = os.path.join(os.path.dirname(os.path.abspath(__file__)), _ref)
    if os.path.isdir(_ref):
        sys.path.insert(0, _ref)
        break
import hrnet  # noqa: E402
import model  # noqa: E402


def timed(fn, repeat, warmups=3):
    with torch.no_grad():
        for _ in range(warmups):
            fn()
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            times.append((time.perf_counter() - t0) * 1e3)
    return {"median_ms": statistics.median(times), "min_ms": min(times), "max_ms": max(times)}


def loaded_blas():
    """The BLAS library this process actually mapped (Debian's libblas.so.3 is an alternative)."""
    libs = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            path = line.split()[-1]
            if "blas" in os.path.basename(path).lower():
                libs.add(os.path.realpath(path))
    return sorted(libs)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--config", choices=["base", "tiny"], default="base",
                    help="tiny: 64 tokens and 2 clips, as vmp_bench --config tiny")
    args = ap.parse_args()
    threads = os.cpu_count() or 1
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    entries = {}

    m = 64 if args.config == "tiny" else 1024
    clips = 2 if args.config == "tiny" else 16
    for n, k in [(256, 256), (768, 256), (1024, 256), (256, 1024), (1024, 1024)]:
        lin = torch.nn.Linear(k, n).eval()
        x = torch.randn(m, k)
        entries[f"linear M={m} N={n} K={k}"] = timed(lambda: lin(x), args.repeat)

    q = torch.randn(clips, 4, 64, 64)
    k = torch.randn(clips, 4, 64, 64)
    v = torch.randn(clips, 4, 64, 64)

    def attention():
        p = torch.softmax(q @ k.transpose(-1, -2) / 8.0, dim=-1)
        return p @ v

    entries[f"attention B={clips} H=4 L=64 dh=64"] = timed(attention, args.repeat)

    layer = torch.nn.TransformerEncoderLayer(256, 4, 1024, dropout=0.0, activation="gelu").eval()
    xs = torch.randn(64, clips, 256)  # (T, B, C), batch_first=False as ACTOR uses it
    entries[f"TransformerEncoderLayer {clips}x64x256 ff1024"] = timed(lambda: layer(xs), args.repeat)

    # Convolutions as vmp_bench names them: NCHW batch 1 through oneDNN, with bias and ReLU.
    convs = ([("conv3x3 64->64 @14x14", 64, 64, 14, 3, 1), ("conv1x1 64->32 @14x14", 64, 32, 14, 1, 1),
              ("stem conv3x3 s2 3->64 @32x32", 3, 64, 32, 3, 2)] if args.config == "tiny" else
             [("conv3x3 256->256 @56x56", 256, 256, 56, 3, 1), ("conv3x3 32->32 @56x56", 32, 32, 56, 3, 1),
              ("conv3x3 64->64 @28x28", 64, 64, 28, 3, 1), ("conv3x3 128->128 @14x14", 128, 128, 14, 3, 1),
              ("conv3x3 256->256 @7x7", 256, 256, 7, 3, 1), ("conv1x1 256->64 @56x56", 256, 64, 56, 1, 1),
              ("stem conv3x3 s2 3->64 @224x224", 3, 64, 224, 3, 2)])
    for name, cin, cout, hw, k, stride in convs:
        conv = torch.nn.Conv2d(cin, cout, k, stride=stride, padding=k // 2).eval()
        x = torch.randn(1, cin, hw, hw)
        entries[name] = timed(lambda: torch.relu(conv(x)), args.repeat)

    # The image backbone, vmp/reference/hrnet.py (random weights; eval mode).
    if args.config == "tiny":
        net, size, tag = hrnet.HRNet(width=8, head=(8, 16, 32, 64)).eval(), 64, "HRNet-W8 64x64"
    else:
        net, size, tag = hrnet.HRNet().eval(), 224, "HRNet-W32 224x224"
    for batch in (1, 4):
        images = torch.randn(batch, 3, size, size)
        entries[f"{tag} batch {batch}"] = timed(lambda: net(images), max(3, args.repeat // 3))

    # The motion VAE, batch 1, as vmp_bench names it.
    cfg = dict(model.TINY, mapping_layers=3) if args.config == "tiny" else model.BASE
    tag = args.config
    enc, gen = model.MotionEncoder(cfg).eval(), model.MotionGenerator(cfg).eval()
    for T in (16, 128):
        x = torch.randn(1, T, cfg["features"])
        valid = torch.ones(1, T, dtype=torch.bool)
        z = torch.randn(1, cfg["d_model"])
        entries[f"motion encoder {tag} T={T}"] = timed(lambda: enc(x, valid), args.repeat)
        entries[f"motion generator {tag} T={T}"] = timed(lambda: gen.raw(z, valid), args.repeat)

    # The video encoder on one clip, images [1, T, 3, S, S], every frame valid.
    vcfg = model.VIDEO_TINY if args.config == "tiny" else model.VIDEO_BASE
    T = 8 if args.config == "tiny" else 16
    venc = model.VideoEncoder(vcfg).eval()
    clip = torch.randn(1, T, 3, vcfg["image"], vcfg["image"])
    valid = torch.ones(1, T, dtype=torch.bool)
    entries[f"video encoder {tag} T={T}"] = timed(lambda: venc(clip, valid), max(3, args.repeat // 3))
    clips4, valid4 = torch.randn(4, T, 3, vcfg["image"], vcfg["image"]), torch.ones(4, T, dtype=torch.bool)
    entries[f"video encoder {tag} 4 clips T={T}"] = timed(lambda: venc(clips4, valid4), max(2, args.repeat // 3), 1)

    # The capture path: video encoder -> mu -> generator -> finished motion -> SMPL, with a random body
    # of SMPL's sizes (vmp_bench uses its synthetic body; the timing does not depend on the values).
    import smpl  # noqa: E402
    mcfg = dict(model.TINY, mapping_layers=3) if args.config == "tiny" else model.BASE
    gen = model.MotionGenerator(mcfg).eval()
    V = 6890
    body = {"v_template": torch.randn(V, 3), "shapedirs": torch.randn(V, 3, 10) * 0.01,
            "posedirs": torch.randn(V, 3, 207) * 0.01, "J_regressor": torch.softmax(torch.randn(24, V), 1),
            "weights": torch.softmax(torch.randn(V, 24), 1),
            "parents": torch.tensor([-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21])}

    def capture():
        mu, _, cam, _ = venc(clip, valid)
        motion, _ = gen(mu, valid)
        m = motion.flatten(0, 1)
        rot = smpl.rot6d_to_matrix(m[:, 3:147].reshape(-1, 24, 6))
        return smpl.smpl_forward(body, rot, m[:, 147:157], m[:, :3]), cam

    entries[f"capture {tag} T={T}"] = timed(capture, max(3, args.repeat // 3))

    print(json.dumps({"entries": entries, "threads": threads, "torch": torch.__version__, "blas": loaded_blas(),
                      "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY", "")}))


if __name__ == "__main__":
    main()
