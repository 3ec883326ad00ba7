#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Scores a landmark capture model folder on held-out views as train_landmarks.py scores it when it ends (as
the lifter is, averaged with the mirror image, and both passes fitted to BlazePose's image points, then
averaged, as `vmp capture` runs it by default) and writes the figures into its video_encoder.safetensors'
metadata ("trained"), the weights byte for byte as they were. For a model trained before a figure existed,
or after the way capture runs it changed.

    /usr/bin/python3 vmp/reference/rescore_lifter.py --model vmp/data/capture --holdout build/lm_views_held \\
        --prior build/prior8 --body build/random/body.safetensors
"""
import json
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from fit_landmarks import gauss_newton_fit, load_directions  # noqa: E402
from train_landmarks import EVAL_NAMES, evaluate, held_out_arguments, lifter_and_generator, load_rendered, report  # noqa: E402
from train_prior import Body  # noqa: E402
from train_video import prior_encoder  # noqa: E402


def main():
    ap = held_out_arguments(__doc__.split("\n\n")[0])
    ap.add_argument("--fit", type=int, default=4, metavar="N",
                    help="Gauss-Newton steps of the fit to the image points (`vmp capture --fit`'s default)")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    path = os.path.join(a.model, "video_encoder.safetensors")
    tensors, meta = safetensors_io.load(path)
    config = json.loads(meta["config"])
    if config.get("kind") != "landmarks" or "trained" not in config:
        sys.exit(f"rescore_lifter: {path} is not a trained landmark lifter")
    enc, gen = lifter_and_generator(a.model, a.model)  # with the generator the folder ships with
    body = Body(a.body)
    held = load_rendered(a.holdout, body, prior_encoder(a.prior))
    e, e_mirror = evaluate(enc, gen, body, held), evaluate(enc, gen, body, held, mirror_average=True)
    report("as the lifter is", e)
    report("averaged with the mirror image", e_mirror)
    # The fit moves the latent along the folder's fit directions, as vmp::Model loads them (every axis without).
    path_d = os.path.join(a.model, "fit_directions.safetensors")
    directions = load_directions(path_d) if os.path.exists(path_d) else None
    fit = gauss_newton_fit(gen, body, a.fit, directions=directions)
    e_fit = evaluate(enc, gen, body, held, mirror_average=True, refine=fit, batch=20)
    report(f"both passes fitted ({a.fit} steps), then averaged", e_fit)
    trained = config["trained"]
    if trained.get("heldout_views") not in (None, held["f_bp"].shape[0]):
        sys.exit(f"rescore_lifter: {path} was scored on {trained['heldout_views']} views, {a.holdout} has "
                 f"{held['f_bp'].shape[0]}: not the same held-out set")
    trained.update({"heldout_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES, e)})
    trained.update({"heldout_mirror_average_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES[:7], e_mirror)})
    trained.update({"heldout_fit_" + n: round(float(x), 3) for n, x in zip(EVAL_NAMES[:7], e_fit)})
    trained["heldout_fit_iterations"] = a.fit
    trained["heldout_fit_directions"] = 0 if directions is None else int(directions.shape[0])
    meta["config"] = json.dumps(config)
    safetensors_io.save(path, tensors, meta)
    print(f"rescore_lifter: wrote the figures into {path}")


if __name__ == "__main__":
    main()
