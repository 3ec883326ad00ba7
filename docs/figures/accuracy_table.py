#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The README's accuracy table, from what ships and what docs/make_figures.sh measured with it:
the capture model's held-out figures and the prior's floor (in vmp/data/capture's metadata, written by
train_landmarks.py), the HRNet model's on the same clips (same metadata), the real clip's capture against
MediaPipe's own landmarks, and the prior's held-out table (`vmp eval --dataset --report`).

    python3 docs/figures/accuracy_table.py --capture vmp/data/capture --squats build/figures/squats/motion.json \\
        --mediapipe vmp/data/video/pose_squats.full.json --prior-report build/figures/prior_heldout.md
"""
import argparse
import json
import math
import re
import struct
import sys

# BlazePose point -> SMPL joint (vmp/reference/body_landmarks.py TO_SMPL): hips, knees, ankles, shoulders, elbows, wrists.
TO_SMPL = {23: 1, 24: 2, 25: 4, 26: 5, 27: 7, 28: 8, 11: 16, 12: 17, 13: 18, 14: 19, 15: 20, 16: 21}


def safetensors_metadata(path):
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        return json.loads(f.read(n)).get("__metadata__", {})


def real_clip_px(motion_json, mediapipe_json):
    got = json.load(open(motion_json))["per_frame"]
    want = json.load(open(mediapipe_json))
    if len(got) != len(want):
        sys.exit(f"accuracy_table: {motion_json} has {len(got)} frames, {mediapipe_json} {len(want)}")
    d = [math.dist(g["joints_2d"][j][:2], w[b][:2]) for g, w in zip(got, want) for b, j in TO_SMPL.items()]
    return sum(d) / len(d)


def prior_all_row(report):
    """The 'all' row of `vmp eval --dataset --report`: its cells by the header's names."""
    rows = [[c.strip() for c in line.strip().strip("|").split("|")] for line in open(report) if line.startswith("|")]
    header = rows[0]
    for r in rows[2:]:
        if r[0].strip("*") == "all":
            return dict(zip(header, [c.strip("*") for c in r]))
    sys.exit(f"accuracy_table: no 'all' row in {report}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--capture", required=True)
    ap.add_argument("--squats", required=True, help="motion.json of the capture of pose_squats.mp4")
    ap.add_argument("--mediapipe", required=True, help="MediaPipe's landmarks for the same clip")
    ap.add_argument("--prior-report", required=True)
    ap.add_argument("--walk-eval", required=True, help="`vmp eval --capture` of the quick start's walk: its last line")
    a = ap.parse_args()
    meta = json.loads(safetensors_metadata(a.capture + "/video_encoder.safetensors")["config"])["trained"]
    n = meta["heldout_views"]
    px = real_clip_px(a.squats, a.mediapipe)
    p = prior_all_row(a.prior_report)
    f = lambda k: f"{meta[k]:.1f}"  # noqa: E731
    rows = [
        "| shipped model | measured on | MPJPE | PA-MPJPE | other | seed paper |",
        "|---|---|---|---|---|---|",
        f"| capture, `vmp/data/capture` (BlazePose full, the landmark lifter, the prior; the default) | {n} rendered clips "
        f"of validation takes, randomised scenes and cameras | {f('heldout_mpjpe_mm')} mm | {f('heldout_pa_mpjpe_mm')} mm | "
        f"accel. error {f('heldout_accel_mm')} mm/frame² | no comparable figure: the paper scores real video with 3-D "
        "truth (3DPW, Human3.6M), which this project cannot have |",
        f"| the same, on the 12 points BlazePose shares with SMPL | the same clips | {f('heldout_mpjpe12_mm')} mm | "
        f"{f('heldout_pa_mpjpe12_mm')} mm | accel. error {f('heldout_accel12_mm')} mm/frame² | |",
        f"| BlazePose's own world points, the same 12 points | the same clips | {f('heldout_blazepose_mpjpe12_mm')} mm | "
        f"{f('heldout_blazepose_pa_mpjpe12_mm')} mm | accel. error {f('heldout_blazepose_accel12_mm')} mm/frame² | |",
        f"| the prior's own floor (its encoder's latent of the true motion, the true rotation) | the same clips | "
        f"{f('heldout_prior_floor_mpjpe_mm')} mm | {f('heldout_prior_floor_pa_mpjpe_mm')} mm | | |",
    ]
    if "heldout_hrnet_mpjpe_mm" in meta:
        rows.append(f"| capture, `--model hrnet` (the paper's HRNet image encoder, trained on renders) | the same clips | "
                    f"{f('heldout_hrnet_mpjpe_mm')} mm | {f('heldout_hrnet_pa_mpjpe_mm')} mm | fails on real people | |")
    walk = re.search(r"MPJPE ([0-9.]+) mm \(pelvis-aligned\), PA-MPJPE ([0-9.]+) mm, 2-D ([0-9.]+) px", open(a.walk_eval).read())
    if not walk:
        sys.exit(f"accuracy_table: {a.walk_eval} holds no `vmp eval --capture` result")
    rows += [
        f"| capture, the quick start's accuracy clip (CMU 35_03, a validation take, drawn on the stand-in body) | its true "
        f"motion | {walk[1]} mm | {walk[2]} mm | 2-D {walk[3]} px | |",
        f"| capture of a real person, `pose_squats.mp4` | MediaPipe's own landmarks (tfjs-models' tests) | | | the 12 points "
        f"{px:.1f} px from them (720x1280 frames) | |",
        f"| motion prior, `vmp/data/prior` (rectify, sample, interpolate) | {p['clips']} validation takes, {p['minutes']} min | "
        f"{p['recon MPJPE']} mm | {p['recon PA-MPJPE']} mm | rectify (guarded): {p['noisy MPJPE']} -> {p['rectified MPJPE']} mm "
        f"under 0.1 rad / 2 cm noise, accel. error {p['noisy accel err']} -> {p['rectified accel err']} mm/frame² (smoothing "
        f"alone: {p['smoothed MPJPE']} mm, {p['smoothed accel err']}) | VAE on AMASS: 42.1 / 31.6 mm (Table 3) |",
    ]
    print("\n".join(rows))


if __name__ == "__main__":
    main()
