#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Markdown tables from one `vmp_bench all --torch --json FILE` run, so that the speed figures in
README.md and docs/PERFORMANCE.md come from a recorded run, not from hand-copied numbers
(docs/make_figures.sh fills them; `--bench` there reruns the benchmark first).

    python3 docs/figures/performance_table.py docs/bench/vmp_bench.json --summary   README.md's table
    python3 docs/figures/performance_table.py docs/bench/vmp_bench.json --all       every entry

Each row: vmp's median, its share of the ceiling measured in the same run (arithmetic, or the shader
copy for memory-bound entries), the per-second figure where the entry has one, and the peers of the
same run: PyTorch at its fastest (mode named) and, for BlazePose, the original TFLite runtime.
"""
import json
import sys

# README.md's rows: what a user of capture and of the engine asks first.
SUMMARY = [
    ("capture, landmark model full (walk.mp4, 25 fps)", "capture, the default (BlazePose full + lifter + prior), 640x480 video at 25 fps"),
    ("capture, landmark model full (pose_squats.mp4)", "the same on 720x1280 video at 5 fps (five lifter frames a video frame)"),
    ("capture, landmark model lite (pose_squats.mp4)", "the same with `--landmarks lite`"),
    ("blazepose full", "BlazePose full, one 256x256 crop"),
    ("blazepose lite", "BlazePose lite, one crop"),
    ("linear M=1024 N=1024 K=1024", "GEMM 1024 x 1024 x 1024"),
    ("attention B=16 H=4 L=64 dh=64", "attention, 16 x 4 heads x 64 tokens"),
    ("HRNet-W32 224x224 batch 4", "HRNet-W32 224x224, batch 4 (the paper's encoder)"),
    ("capture base T=16", "capture with the HRNet encoder (`--model vmp/data/capture_hrnet`), 16 frames"),
]


def fmt_ms(ms):
    return f"{ms / 1000:.2f} s" if ms >= 1000 else (f"{ms:.1f} ms" if ms >= 10 else f"{ms:.2f} ms")


def median_ms(e):
    t = e["timing"]
    return (t.get("gpu_ms") or t["wall_ms"])["median"] if t.get("gpu_ms", {}).get("median", 0) > 0 else t["wall_ms"]["median"]


def row(e, label=None):
    ms = median_ms(e)
    share = f"{e['ratio']:.2f}x {'copy' if e['bound'] == 'memory' else 'arithmetic'}"
    per_s = f"{e['items_per_s']:.1f} {e['item_unit']}/s" if e.get("items_per_s") else ""
    torch = (f"{fmt_ms(e['torch_ms'])} ({e['torch_mode']}): {e['speed_vs_torch']:.2f}x" if e.get("torch_ms") else "")
    tflite = f"{fmt_ms(e['tflite_ms'])}: {e['speed_vs_tflite']:.2f}x" if e.get("tflite_ms") else ""
    return f"| {label or e['name']} | {fmt_ms(ms)} | {per_s} | {share} | {torch} | {tflite} |"


def header(report):
    host, dev, c = report["host"], report["device"], report["ceilings"]
    meta = report["vmp_bench"]
    return (f"`vmp_bench all --torch` at {meta['revision']} ({meta['build_type']}, medians of {meta['repeat']}); "
            f"{host['cpu']}, {host['threads']} threads, {dev['name']} ({dev['driver']}); in-run ceilings "
            f"{c['gflops']:.0f} GFLOP/s arithmetic, {c['shader_copy_gbps']:.1f} GB/s shader copy; PyTorch "
            f"{report['torch'].get('version', '')} on {report['torch'].get('threads', 0)} threads.")


def main():
    if len(sys.argv) != 3 or sys.argv[2] not in ("--summary", "--all"):
        sys.exit(__doc__.strip())
    report = json.load(open(sys.argv[1]))
    entries = {e["name"]: e for e in report["entries"] if e.get("ok")}
    lines = [header(report), "",
             "| entry | vmp | per second | share of the in-run ceiling | PyTorch at its fastest: vmp speed | "
             "original TFLite runtime (1 thread): vmp speed |",
             "|---|---|---|---|---|---|"]
    if sys.argv[2] == "--summary":
        missing = [name for name, _ in SUMMARY if name not in entries]
        if missing:
            sys.exit(f"performance_table: {sys.argv[1]} has no {missing}: run vmp_bench all --torch")
        lines += [row(entries[name], label) for name, label in SUMMARY]
    else:
        lines += [row(e) for e in report["entries"] if e.get("ok")]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
