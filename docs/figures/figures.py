#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Every headline figure of the docs, by name, from what ships and what docs/make_figures.sh measured with it,
written as one JSON object {name: text}. The README's accuracy table (accuracy_table.py) and the figures
inside the docs' prose (fill_inline.py: <!--f:NAME-->text<!--/f-->) are drawn from it, so that a change of
weights or a new benchmark run that forgets the docs shows up in the diff.

    python3 docs/figures/figures.py --capture vmp/data/capture --squats build/figures/squats/motion.json \\
        --mediapipe vmp/data/video/pose_squats.full.json --prior-report build/figures/prior_heldout.md \\
        --prior-report-fit0 build/figures/prior_heldout_fit0.md --walk-eval build/figures/walk_eval.txt \\
        --blazepose-log build/figures/test_blazepose.txt \\
        --rectify-log build/figures/test_rectify_guard.txt --stream-log build/figures/test_capture_stream.txt \\
        --bench docs/bench/vmp_bench.json -o build/figures/figures.json

Names: capture.* (vmp/data/capture's held-out figures, its metadata, as `vmp capture` runs it by default),
capture_fit.* (the same: the fit to the image points), capture_mirror.* (the mirror average alone, `--fit 0`) and
capture_single.* (the lifter alone, `--fit 0 --no-mirror-average`), walk.* (the quick start's accuracy
clip), squats.px12 (the real clip against MediaPipe), prior.* (the 'all' row of `vmp eval --dataset`; prior_fit0.* with --fit 0),
agreement.* and tracker.* (test_blazepose's printout), rectify_walk.* (test_rectify_guard's), live.*
(test_capture_stream's), bench.* (the recorded vmp_bench run; an entry's
name in lower case with runs of other characters as '_').
"""
import argparse
import json
import math
import os
import re
import struct
import sys

from performance_table import fmt_ms, median_ms  # the speed tables' own formatting, so that both read alike

# BlazePose point -> SMPL joint (vmp/reference/body_landmarks.py TO_SMPL): hips, knees, ankles, shoulders, elbows, wrists.
TO_SMPL = {23: 1, 24: 2, 25: 4, 26: 5, 27: 7, 28: 8, 11: 16, 12: 17, 13: 18, 14: 19, 15: 20, 16: 21}

# vmp/data/capture's metadata key (train_landmarks.py's "trained") -> figure name.
CAPTURE_KEYS = {
    "heldout_mpjpe_mm": "capture.mpjpe", "heldout_pa_mpjpe_mm": "capture.pa_mpjpe", "heldout_2d_px": "capture.px",
    "heldout_accel_mm": "capture.accel", "heldout_mpjpe12_mm": "capture.mpjpe12",
    "heldout_pa_mpjpe12_mm": "capture.pa_mpjpe12", "heldout_accel12_mm": "capture.accel12",
    "heldout_blazepose_mpjpe12_mm": "blazepose_world.mpjpe12", "heldout_blazepose_pa_mpjpe12_mm": "blazepose_world.pa_mpjpe12",
    "heldout_blazepose_accel12_mm": "blazepose_world.accel12", "heldout_prior_floor_mpjpe_mm": "capture_floor.mpjpe",
    "heldout_prior_floor_pa_mpjpe_mm": "capture_floor.pa_mpjpe", "heldout_prior_floor_accel_mm": "capture_floor.accel",
    "heldout_hrnet_mpjpe_mm": "hrnet.mpjpe", "heldout_hrnet_pa_mpjpe_mm": "hrnet.pa_mpjpe", "heldout_hrnet_2d_px": "hrnet.px",
    "heldout_hrnet_accel_mm": "hrnet.accel",
}


def fail(msg):
    sys.exit(f"figures: {msg}")


def safetensors_metadata(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        return json.loads(f.read(n)).get("__metadata__", {})


def capture_figures(folder):
    """capture.* are what `vmp capture` gives by default: both passes of each window (its own and its mirror
    image's) fitted to BlazePose's image points, then averaged, where the metadata has those figures
    (heldout_fit_*, rescore_lifter.py); capture_mirror.* the mirror average without the fit (`--fit 0`);
    capture_single.* the lifter alone (`--fit 0 --no-mirror-average`). A model scored before a way of running
    it existed gives capture.* from the next simpler one."""
    meta = json.loads(safetensors_metadata(os.path.join(folder, "video_encoder.safetensors"))["config"])["trained"]
    out = {"capture.views": str(meta["heldout_views"])}
    out.update({name: f"{meta[key]:.1f}" for key, name in CAPTURE_KEYS.items() if key in meta})
    single = {name: out[name] for name in CAPTURE_KEYS.values() if name.startswith("capture.") and name in out}
    out.update({name.replace("capture.", "capture_single.", 1): v for name, v in single.items()})
    for form, prefix in (("capture_mirror.", "heldout_mirror_average_"), ("capture_fit.", "heldout_fit_")):
        got = {name: f"{meta[key.replace('heldout_', prefix, 1)]:.1f}" for key, name in CAPTURE_KEYS.items()
               if name.startswith("capture.") and key.replace("heldout_", prefix, 1) in meta}
        out.update({name.replace("capture.", form, 1): v for name, v in got.items()})
        out.update(got)  # capture.*: the last way of running it that has figures, the default
    if "heldout_fit_iterations" in meta:
        out["capture_fit.iterations"] = str(meta["heldout_fit_iterations"])
        out["capture_fit.directions"] = str(meta["heldout_fit_directions"])
    return out


def squats_px(motion_json, mediapipe_json):
    """Mean distance of the capture's 12 joints that BlazePose shares with SMPL to MediaPipe's own points."""
    got = json.load(open(motion_json))["per_frame"]
    want = json.load(open(mediapipe_json))
    if len(got) != len(want):
        fail(f"{motion_json} has {len(got)} frames, {mediapipe_json} {len(want)}")
    d = [math.dist(g["joints_2d"][j][:2], w[b][:2]) for g, w in zip(got, want) for b, j in TO_SMPL.items()]
    return {"squats.px12": f"{sum(d) / len(d):.1f}"}


def walk_figures(eval_txt):
    m = re.search(r"MPJPE ([0-9.]+) mm \(pelvis-aligned\), PA-MPJPE ([0-9.]+) mm, 2-D ([0-9.]+) px", open(eval_txt).read())
    if not m:
        fail(f"{eval_txt} holds no `vmp eval --capture` result")
    return {"walk.mpjpe": m[1], "walk.pa_mpjpe": m[2], "walk.px": m[3]}


def prior_figures(report, prefix="prior."):
    """The 'all' row of `vmp eval --dataset --report`, as <prefix><column> (lower case, '_' for other characters)."""
    rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in open(report) if line.startswith("|")]
    # The two "ratio" columns are named after the column before each: rectified_mpjpe_ratio, rectified_accel_err_ratio.
    names = [slug(h) if h != "ratio" else slug(rows[0][i - 1]) + "_ratio" for i, h in enumerate(rows[0])]
    for r in rows[2:]:
        if r[0].strip("*") == "all":
            return {prefix + n: c.strip("*") for n, c in zip(names, r)}
    fail(f"no 'all' row in {report}")


def sci(x):
    """1.9e-05 -> 1.9e-5, as the docs write it."""
    mant, exp = f"{float(x):.1e}".split("e")
    return f"{mant}e{int(exp)}"


def blazepose_figures(log):
    text = open(log).read()
    out = {}
    for m in re.finditer(r"^(lite|full|heavy): max \|engine - TFLite\| over \d+ real crops: landmarks (\S+) px, "
                         r"world (\S+) m, flag (\S+),", text, re.M):
        out.update({f"agreement.{m[1]}.px": sci(m[2]), f"agreement.{m[1]}.world": sci(m[3]), f"agreement.{m[1]}.flag": sci(m[4])})
    m = re.search(r"^detector: max .* box and keypoints (\S+) px, score (\S+)$", text, re.M)
    if m:
        out.update({"agreement.detector.px": sci(m[1]), "agreement.detector.score": sci(m[2])})
    m = re.search(r"^pose_squats\.mp4, full model, (\d+) frames .* mean (\S+) px, max (\S+) px; world mean (\S+) m, "
                  r"max (\S+) m$", text, re.M)
    if m:
        out.update({"tracker.frames": m[1], "tracker.mean_px": f"{float(m[2]):.1f}", "tracker.max_px": f"{float(m[3]):.0f}",
                    "tracker.mean_world": f"{float(m[4]):.3f}", "tracker.max_world": f"{float(m[5]):.2f}"})
    if "agreement.full.px" not in out or "tracker.mean_px" not in out:
        fail(f"{log} is not test_blazepose's printout with the goldens and the squats clip")
    return out


def rectify_guard_figures(log):
    """test_rectify_guard's walk (CMU 131_01, held out of the prior) under the README's noise."""
    text = open(log).read()
    m = re.search(r"^noisy: MPJPE (\S+) mm, accel error (\S+); rectified without the guard: (\S+) mm, (\S+); "
                  r"with it: (\S+) mm, (\S+)$", text, re.M)
    n = re.search(r"^the guard's fallback alone \(the denoised input\): (\S+) mm, (\S+); the clean walk rectified: "
                  r"(\S+) mm$", text, re.M)
    if not m or not n:
        fail(f"{log} is not test_rectify_guard's printout")
    keys = ["noisy_mpjpe", "noisy_accel", "prior_mpjpe", "prior_accel", "guarded_mpjpe", "guarded_accel"]
    out = {"rectify_walk." + k: v for k, v in zip(keys, m.groups())}
    out.update({"rectify_walk.fallback_mpjpe": n[1], "rectify_walk.fallback_accel": n[2], "rectify_walk.clean_mpjpe": n[3]})
    return out


def capture_stream_figures(log):
    """test_capture_stream: live capture of the squats clip against batch capture, its waits, provisional frames."""
    text = open(log).read()
    m = re.search(r"^settle 4: .*\(stated latency (\S+) s, (\S+) s for the first\); against batch capture: 2-D (\S+) px "
                  r"mean, (\S+) px max, joints (\S+) mm$", text, re.M)
    n = re.search(r"^\d+ provisional frames, (\S+) px from their final poses on average$", text, re.M)
    if not m or not n:
        fail(f"{log} is not test_capture_stream's printout")
    return {"live.latency_s": m[1], "live.first_latency_s": m[2], "live.px_mean": f"{float(m[3]):.1f}",
            "live.px_max": f"{float(m[4]):.1f}", "live.mm": f"{float(m[5]):.1f}", "live.provisional_px": n[1]}


def slug(name):
    return re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")


def bench_figures(path):
    report = json.load(open(path))
    meta, host = report["vmp_bench"], report["host"]
    out = {"bench.revision": meta["revision"], "bench.cpu": host["cpu"], "bench.threads": str(host["threads"])}
    for e in report["entries"]:
        if not e.get("ok", True):
            continue
        key = "bench." + slug(e["name"])
        out[key + ".time"] = fmt_ms(median_ms(e))
        out[key + ".share"] = f"{e['ratio']:.2f}x"
        if e.get("items_per_s"):
            out[key + ".per_s"] = f"{e['items_per_s']:.1f}"
        if e.get("torch_ms"):
            out[key + ".vs_torch"] = f"{e['speed_vs_torch']:.2f}x"
            out[key + ".torch_time"] = fmt_ms(e["torch_ms"])
        if e.get("tflite_ms"):
            out[key + ".vs_tflite"] = f"{e['speed_vs_tflite']:.2f}x"
            out[key + ".tflite_time"] = fmt_ms(e["tflite_ms"])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--capture", required=True, help="the shipped capture model folder (vmp/data/capture)")
    ap.add_argument("--squats", required=True, help="motion.json of the capture of pose_squats.mp4")
    ap.add_argument("--mediapipe", required=True, help="MediaPipe's landmarks for the same clip")
    ap.add_argument("--prior-report", required=True, help="`vmp eval --dataset --report` of the shipped prior")
    ap.add_argument("--prior-report-fit0", required=True, help="the same with --fit 0 (the encoder's mean), as prior_fit0.*")
    ap.add_argument("--walk-eval", required=True, help="`vmp eval --capture` of the quick start's walk: its last line")
    ap.add_argument("--blazepose-log", required=True, help="what ./build/tests/test_blazepose printed")
    ap.add_argument("--rectify-log", required=True, help="what ./build/tests/test_rectify_guard printed")
    ap.add_argument("--stream-log", required=True, help="what ./build/tests/test_capture_stream printed")
    ap.add_argument("--bench", required=True, help="the recorded `vmp_bench all --torch --json` run")
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    figures = {}
    for part in (capture_figures(a.capture), squats_px(a.squats, a.mediapipe), walk_figures(a.walk_eval),
                 prior_figures(a.prior_report), prior_figures(a.prior_report_fit0, "prior_fit0."), blazepose_figures(a.blazepose_log), rectify_guard_figures(a.rectify_log),
                 capture_stream_figures(a.stream_log), bench_figures(a.bench)):
        figures.update(part)
    with open(a.out + ".tmp", "w") as f:
        json.dump(figures, f, indent=1, sort_keys=True)
    os.replace(a.out + ".tmp", a.out)


if __name__ == "__main__":
    main()
