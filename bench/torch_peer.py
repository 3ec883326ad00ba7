#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""PyTorch CPU peer for vmp_bench: times the same shapes vmp_bench runs, on the CPU, in every mode a
PyTorch user would pick, and prints one JSON object {"entries": {name: {"median_ms", "min_ms", "max_ms",
"mode", "modes": {mode: median_ms}, "eager_ms"}}, "threads", "torch", "blas", "omp_wait_policy"}.

Each entry is timed in each of MODES that applies to it and reported at its fastest, named in "mode":
  eager                   no_grad, NCHW: the peer vmp_bench used to compare against ("eager_ms")
  inference_mode          torch.inference_mode()
  channels_last           module and input in channels_last (convolutional entries), inference mode
  torchscript_frozen      torch.jit.trace, then torch.jit.freeze (BatchNorm folded into the convs)
  optimize_for_inference  torch.jit.trace, then torch.jit.optimize_for_inference (freezes, folds, and
                          runs convolutions and linears through oneDNN's blocked layout)
The video encoder's backbone runs in chunks of frames: each mode-and-chunk pair HRNet was timed in
(batch 1, batch 4, and the whole clip as one batch, as eager PyTorch does) is a candidate, the fastest per
frame is used, and its name says which ("optimize_for_inference, backbone in chunks of 4").

Run by `vmp_bench --torch` with an interpreter that imports torch (Debian's python3-torch runs on
the system /usr/bin/python3). Medians over --repeat runs after warm-ups, torch.set_num_threads =
core count, eval mode, dropout 0, OpenMP's wait policy as PyTorch leaves it (vmp_bench sets none).
"""
import argparse
import copy
import json
import math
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
import tflite_graph  # noqa: E402

# BlazePose's converted weights: vmp/data/landmarks in the source tree, PREFIX/share/vmp/landmarks installed.
LANDMARK_DIRS = [os.path.join(os.path.dirname(os.path.abspath(__file__)), d)
                 for d in (os.path.join("..", "vmp", "data", "landmarks"), os.path.join("..", "landmarks"))]


def timed(fn, repeat, warmups=3, grad_mode=torch.inference_mode):
    with grad_mode():
        for _ in range(warmups):
            fn()
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            times.append((time.perf_counter() - t0) * 1e3)
    return {"median_ms": statistics.median(times), "min_ms": min(times), "max_ms": max(times)}


MODES = ("eager", "inference_mode", "channels_last", "torchscript_frozen", "optimize_for_inference")


def prepared_module(module, example, mode):
    """(run, to_input): `module` as `mode` prepares it (see MODES; the TorchScript modes trace it on the
    `example` inputs), and what the mode does to each input before the call."""
    module = module.eval()
    if mode in ("eager", "inference_mode"):
        return module, lambda x: x
    if mode == "channels_last":
        cl = copy.deepcopy(module).to(memory_format=torch.channels_last)
        return cl, lambda x: x.contiguous(memory_format=torch.channels_last) if x.dim() == 4 else x
    with torch.no_grad():
        traced = torch.jit.trace(module, tuple(example), check_trace=False)
        script = torch.jit.freeze(traced) if mode == "torchscript_frozen" else torch.jit.optimize_for_inference(traced)
    return script, lambda x: x


def prepared(module, inputs, mode):
    """A callable running `module` on `inputs` (converted once, outside the timing) as `mode` prepares
    it, or None where the mode does not apply (channels_last to an entry without 4-D inputs)."""
    if mode == "channels_last" and not any(x.dim() == 4 for x in inputs):
        return None
    run, to_input = prepared_module(module, inputs, mode)
    xs = [to_input(x) for x in inputs]
    return lambda: run(*xs)


def best_of_modes(module, inputs, repeat, warmups=3, modes=MODES):
    """The entry timed in every mode that applies: the fastest median, named, beside all of them."""
    results = {}
    for mode in modes:
        try:
            fn = prepared(module, inputs, mode)
        except Exception as e:  # a mode a module cannot take (tracing) is left out, and said
            print(f"torch_peer: {type(module).__name__}: {mode} not available: {e}", file=sys.stderr)
            continue
        if fn is not None:
            results[mode] = timed(fn, repeat, warmups, torch.no_grad if mode == "eager" else torch.inference_mode)
    return summarised(results)


def summarised(results):
    mode = min(results, key=lambda m: results[m]["median_ms"])
    out = dict(results[mode], mode=mode, modes={m: r["median_ms"] for m, r in results.items()})
    if "eager" in results:
        out["eager_ms"] = results["eager"]["median_ms"]
    return out


class Fn(torch.nn.Module):
    """A function as a module, so that it can be traced."""

    def __init__(self, fn, *parts):
        super().__init__()
        self.parts = torch.nn.ModuleList(parts)
        self.fn = fn

    def forward(self, *xs):
        return self.fn(*xs)


class ChunkedBackbone(torch.nn.Module):
    """HRNet over [N, 3, H, W] in chunks of `chunk` images through `run` (a prepared backbone), the
    levels concatenated again: what a user does when one large batch runs slower than small ones."""

    def __init__(self, run, chunk):
        super().__init__()
        self.run, self.chunk = run, chunk

    def forward(self, images):
        outs = [self.run(part) for part in images.split(self.chunk)]
        return [torch.cat([o[i] for o in outs]) for i in range(len(outs[0]))]


def chunked_backbone(backbone, size, mode, chunk):
    """The backbone as `mode` prepares it for chunks of `chunk` images of size x size, each chunk's
    input converted as the mode needs inside the call (a user's frames arrive in NCHW)."""
    run, to_input = prepared_module(backbone, [torch.randn(chunk, 3, size, size)], mode)
    return ChunkedBackbone(lambda x: run(to_input(x)), chunk)


def video_modes(venc, fn, backbone, label, repeat, warmups):
    """`fn` (the video encoder, or capture) in eager NCHW with each clip as one batch through HRNet (the
    old peer), and in inference mode with venc's backbone replaced by `backbone`, named `label`."""
    results = {"eager": timed(fn, repeat, warmups, torch.no_grad)}
    original = venc.backbone
    try:
        venc.backbone = backbone
        results[label] = timed(fn, repeat, warmups)
    finally:
        venc.backbone = original
    return summarised(results)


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
    ap.add_argument("--entries", help="a file of entry names, one a line: time only these (vmp_bench passes the "
                                      "entries it ran, so that --filter narrows the peer too)")
    args = ap.parse_args()
    wanted = None
    if args.entries:
        with open(args.entries) as f:
            wanted = {line.rstrip("\n") for line in f if line.strip()}

    def wants(*names):
        return wanted is None or any(n in wanted for n in names)

    threads = os.cpu_count() or 1
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    entries = {}
    heavy = max(3, args.repeat // 3)

    m = 64 if args.config == "tiny" else 1024
    clips = 2 if args.config == "tiny" else 16
    # vmp_bench's GEMM shapes: the transformer's, then the landmark lifter's (66 tokens, bench_gemm.cpp).
    for m_, n, k in [(m, n, k) for n, k in [(256, 256), (768, 256), (1024, 256), (256, 1024), (1024, 1024)]] + \
            [(66, 128, 198), (66, 384, 128), (66, 128, 128), (66, 512, 128), (66, 128, 512)]:
        if wants(f"linear M={m_} N={n} K={k}"):
            entries[f"linear M={m_} N={n} K={k}"] = best_of_modes(torch.nn.Linear(k, n), [torch.randn(m_, k)], args.repeat)

    qkv = [torch.randn(clips, 4, 64, 64) for _ in range(3)]
    def attention(head_dim):
        return Fn(lambda q, k, v: torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(head_dim), dim=-1) @ v)
    if wants(f"attention B={clips} H=4 L=64 dh=64"):
        entries[f"attention B={clips} H=4 L=64 dh=64"] = best_of_modes(attention(64), qkv, args.repeat)
    # The generator's self-attention as rectify's fit batches it (bench_transformer.cpp).
    gen_clips = 8 if args.config == "tiny" else 256
    gen_name = f"generator attention B={gen_clips} H=4 L=32 dh=32"
    if wants(gen_name):
        entries[gen_name] = best_of_modes(attention(32), [torch.randn(gen_clips, 4, 32, 32) for _ in range(3)],
                                          args.repeat)

    # (T, B, C), batch_first=False as ACTOR uses it; batch_first=True (PyTorch's fused fast path in
    # inference) is a mode of its own.
    if wants(f"TransformerEncoderLayer {clips}x64x256 ff1024"):
        layer = torch.nn.TransformerEncoderLayer(256, 4, 1024, dropout=0.0, activation="gelu")
        name = f"TransformerEncoderLayer {clips}x64x256 ff1024"
        entries[name] = best_of_modes(layer, [torch.randn(64, clips, 256)], args.repeat)
        fast = torch.nn.TransformerEncoderLayer(256, 4, 1024, dropout=0.0, activation="gelu", batch_first=True).eval()
        fast.load_state_dict(layer.state_dict())
        xb = torch.randn(clips, 64, 256)
        r = timed(lambda: fast(xb), args.repeat)
        if r["median_ms"] < entries[name]["median_ms"]:
            entries[name].update(r, mode="batch_first fast path")
        entries[name]["modes"]["batch_first fast path"] = r["median_ms"]

    # Convolutions as vmp_bench names them: batch 1, with bias and ReLU.
    convs = ([("conv3x3 64->64 @14x14", 64, 64, 14, 3, 1), ("conv1x1 64->32 @14x14", 64, 32, 14, 1, 1),
              ("stem conv3x3 s2 3->64 @32x32", 3, 64, 32, 3, 2)] if args.config == "tiny" else
             [("conv3x3 256->256 @56x56", 256, 256, 56, 3, 1), ("conv3x3 32->32 @56x56", 32, 32, 56, 3, 1),
              ("conv3x3 64->64 @28x28", 64, 64, 28, 3, 1), ("conv3x3 128->128 @14x14", 128, 128, 14, 3, 1),
              ("conv3x3 256->256 @7x7", 256, 256, 7, 3, 1), ("conv1x1 256->64 @56x56", 256, 64, 56, 1, 1),
              ("stem conv3x3 s2 3->64 @224x224", 3, 64, 224, 3, 2)])
    for name, cin, cout, hw, k, stride in convs:
        if not wants(name):
            continue
        conv = torch.nn.Sequential(torch.nn.Conv2d(cin, cout, k, stride=stride, padding=k // 2), torch.nn.ReLU())
        entries[name] = best_of_modes(conv, [torch.randn(1, cin, hw, hw)], args.repeat)

    # The image backbone, vmp/reference/hrnet.py (random weights; eval mode). Per-frame times of each
    # (mode, batch) pick the video encoder's backbone below.
    if args.config == "tiny":
        net, size, tag = hrnet.HRNet(width=8, head=(8, 16, 32, 64)), 64, "HRNet-W8 64x64"
    else:
        net, size, tag = hrnet.HRNet(), 224, "HRNet-W32 224x224"
    per_frame = {}
    video_names = [f"video encoder {args.config} T={8 if args.config == 'tiny' else 16}",
                   f"video encoder {args.config} 4 clips T={8 if args.config == 'tiny' else 16}",
                   f"capture {args.config} T={8 if args.config == 'tiny' else 16}"]
    for batch in (1, 4):
        # The video entries pick their backbone's mode and chunk from these timings.
        if not wants(f"{tag} batch {batch}", *video_names):
            continue
        e = best_of_modes(net, [torch.randn(batch, 3, size, size)], heavy)
        entries[f"{tag} batch {batch}"] = e
        for mode, ms in e["modes"].items():
            per_frame[(mode, batch)] = ms / batch

    # BlazePose's landmark models on 256x256 crops, the heads the lifter reads (landmarks, flag, world
    # points), from the same weights file and graph the engine runs (vmp/reference/tflite_graph.py).
    for model_name in ("lite", "full"):
        path = next((os.path.join(d, f"pose_landmark_{model_name}.safetensors") for d in LANDMARK_DIRS
                     if os.path.exists(os.path.join(d, f"pose_landmark_{model_name}.safetensors"))), None)
        if path is None:
            print(f"torch_peer: pose_landmark_{model_name}.safetensors not found; BlazePose {model_name} not timed",
                  file=sys.stderr)
            continue
        net = tflite_graph.TfliteGraph(path, tflite_graph.LANDMARK_OUTPUTS).eval()
        for batch in (1, 4):
            if not wants(f"blazepose {model_name}" + ("" if batch == 1 else " batch 4")):
                continue
            entries[f"blazepose {model_name}" + ("" if batch == 1 else " batch 4")] = best_of_modes(
                net, [torch.rand(batch, 3, 256, 256)], args.repeat)

    # The motion VAE, batch 1, as vmp_bench names it.
    cfg = dict(model.TINY, mapping_layers=3) if args.config == "tiny" else model.BASE
    tag = args.config
    enc, gen = model.MotionEncoder(cfg).eval(), model.MotionGenerator(cfg).eval()
    generate = Fn(lambda z, valid: gen.raw(z, valid), gen)
    for T in (16, 128):
        if not wants(f"motion encoder {tag} T={T}", f"motion generator {tag} T={T}"):
            continue
        x = torch.randn(1, T, cfg["features"])
        valid = torch.ones(1, T, dtype=torch.bool)
        z = torch.randn(1, cfg["d_model"])
        entries[f"motion encoder {tag} T={T}"] = best_of_modes(enc, [x, valid], args.repeat)
        entries[f"motion generator {tag} T={T}"] = best_of_modes(generate, [z, valid], args.repeat)

    if wants(*video_names):
        # The video encoder on one clip, images [1, T, 3, S, S], every frame valid; then four clips. The
        # eager run pushes the whole clip through HRNet as one batch: its per-frame time is a candidate too.
        vcfg = model.VIDEO_TINY if args.config == "tiny" else model.VIDEO_BASE
        T = 8 if args.config == "tiny" else 16
        venc = model.VideoEncoder(vcfg).eval()
        clip = torch.randn(1, T, 3, vcfg["image"], vcfg["image"])
        valid = torch.ones(1, T, dtype=torch.bool)
        one_batch = timed(lambda: venc.backbone(clip.flatten(0, 1)), 1, 1, torch.no_grad)["median_ms"]
        per_frame[("eager", T)] = one_batch / T
        # The fastest per frame, prepared once for the three entries below (HRNet ran in that mode above).
        mode, chunk = min(per_frame, key=per_frame.get)
        backbone, label = chunked_backbone(venc.backbone, vcfg["image"], mode, chunk), f"{mode}, backbone in chunks of {chunk}"
        entries[f"video encoder {tag} T={T}"] = video_modes(venc, lambda: venc(clip, valid), backbone, label, heavy, 2)
        clips4, valid4 = torch.randn(4, T, 3, vcfg["image"], vcfg["image"]), torch.ones(4, T, dtype=torch.bool)
        entries[f"video encoder {tag} 4 clips T={T}"] = video_modes(venc, lambda: venc(clips4, valid4), backbone, label,
                                                                   max(2, args.repeat // 5), 1)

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
            mu, _, cam, _, orient = venc(clip, valid)
            motion = model.to_camera(gen(mu, valid)[0], orient, valid)
            m = motion.flatten(0, 1)
            rot = smpl.rot6d_to_matrix(m[:, 3:147].reshape(-1, 24, 6))
            return smpl.smpl_forward(body, rot, m[:, 147:157], m[:, :3]), cam

        entries[f"capture {tag} T={T}"] = video_modes(venc, capture, backbone, label, heavy, 2)

    print(json.dumps({"entries": entries, "threads": threads, "torch": torch.__version__, "blas": loaded_blas(),
                      "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY", "")}))


if __name__ == "__main__":
    main()
