#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The README's accuracy table, from the figures docs/make_figures.sh gathered (figures.py): the capture
model's held-out figures and the prior's floor (vmp/data/capture's metadata, written by train_landmarks.py),
the HRNet model's on the same clips, the quick start's accuracy clip, the real clip's capture against
MediaPipe's own landmarks, and the prior's held-out table (`vmp eval --dataset --report`).

    python3 docs/figures/accuracy_table.py build/figures/figures.json
"""
import json
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip())
    f = json.load(open(sys.argv[1]))
    rows = [
        "| shipped model | measured on | MPJPE | PA-MPJPE | other | seed paper |",
        "|---|---|---|---|---|---|",
        f"| capture, `vmp/data/capture` (BlazePose full, each crop's mirror image averaged in; the landmark lifter, the prior, "
        f"fitted to BlazePose's image points; the default) | {f['capture.views']} "
        f"rendered clips of validation takes, randomised scenes and cameras | {f['capture.mpjpe']} mm | {f['capture.pa_mpjpe']} mm "
        f"| accel. error {f['capture.accel']} mm/frame² | no comparable figure: the paper scores real video with 3-D "
        "truth (3DPW, Human3.6M), which this project cannot have |",
    ]
    if "capture_fit.mpjpe" in f:
        rows.append(f"| the same without fitting each window to BlazePose's image points (`--fit 0`) | the same clips | "
                    f"{f['capture_mirror.mpjpe']} mm | {f['capture_mirror.pa_mpjpe']} mm | accel. error "
                    f"{f['capture_mirror.accel']} mm/frame² | |")
    if "capture_mirror.mpjpe" in f:
        rows.append(f"| ... nor averaging each window with its mirror image (`--fit 0 --no-mirror-average`) | the same clips | "
                    f"{f['capture_single.mpjpe']} mm | {f['capture_single.pa_mpjpe']} mm | accel. error "
                    f"{f['capture_single.accel']} mm/frame² | |")
    rows += [
        f"| the same, on the 12 points BlazePose shares with SMPL | the same clips | {f['capture.mpjpe12']} mm | "
        f"{f['capture.pa_mpjpe12']} mm | accel. error {f['capture.accel12']} mm/frame² | |",
        f"| BlazePose's own world points (as capture runs it, the mirrored crop averaged in), the same 12 points | the same clips | {f['blazepose_world.mpjpe12']} mm | "
        f"{f['blazepose_world.pa_mpjpe12']} mm | accel. error {f['blazepose_world.accel12']} mm/frame² | |",
        f"| the prior's own floor (its encoder's latent of the true motion, the true rotation) | the same clips | "
        f"{f['capture_floor.mpjpe']} mm | {f['capture_floor.pa_mpjpe']} mm | | |",
    ]
    if "hrnet.mpjpe" in f:
        rows.append(f"| capture, `--model hrnet` (the paper's HRNet image encoder, trained on renders) | the same clips | "
                    f"{f['hrnet.mpjpe']} mm | {f['hrnet.pa_mpjpe']} mm | fails on real people | |")
    rows += [
        f"| capture, the quick start's accuracy clip (CMU 35_03, a validation take, drawn on the stand-in body) | its true "
        f"motion | {f['walk.mpjpe']} mm | {f['walk.pa_mpjpe']} mm | 2-D {f['walk.px']} px | |",
        f"| capture of a real person, `pose_squats.mp4` | MediaPipe's own landmarks (tfjs-models' tests) | | | the 12 points "
        f"{f['squats.px12']} px from them (720x1280 frames) | |",
        f"| motion prior, `vmp/data/prior` (rectify, sample, interpolate; each window's latent fitted to the motion, the "
        f"default) | {f['prior.clips']} validation takes, "
        f"{f['prior.minutes']} min | {f['prior.recon_mpjpe']} mm | {f['prior.recon_pa_mpjpe']} mm | rectify (guarded): "
        f"{f['prior.noisy_mpjpe']} -> {f['prior.rectified_mpjpe']} mm under 0.1 rad / 2 cm noise, accel. error "
        f"{f['prior.noisy_accel_err']} -> {f['prior.rectified_accel_err']} mm/frame² (smoothing alone: "
        f"{f['prior.smoothed_mpjpe']} mm, {f['prior.smoothed_accel_err']}) | VAE on AMASS: 42.1 / 31.6 mm (Table 3) |",
        f"| the same with the encoder's mean, as the paper (`--fit 0`) | the same takes | {f['prior_fit0.recon_mpjpe']} mm | "
        f"{f['prior_fit0.recon_pa_mpjpe']} mm | rectify (guarded): {f['prior_fit0.noisy_mpjpe']} -> "
        f"{f['prior_fit0.rectified_mpjpe']} mm, accel. error {f['prior_fit0.noisy_accel_err']} -> "
        f"{f['prior_fit0.rectified_accel_err']} mm/frame² | |",
    ]
    print("\n".join(rows))


if __name__ == "__main__":
    main()
