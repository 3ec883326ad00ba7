#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The latent directions `vmp capture --fit` moves a window's latent along (docs/BLAZEPOSE.md, "Fitting to
BlazePose's image points"): the principal directions of the prior's latents of training windows, so that
the fit's forward differences need a few decodes a step instead of one per latent dimension.

    /usr/bin/python3 vmp/reference/fit_directions.py --dataset build/dataset --prior vmp/data/prior \\
        --out vmp/data/capture/fit_directions.safetensors

Windows of the dataset's training split, drawn as the prior trains on them (train_prior.augmented_window:
mirrored, speed-changed, canonical), through the prior's motion encoder; the top principal directions of
their mu (centred), unit rows [k, d], largest variance first. Validation takes are never read.
"""
import argparse
import itertools
import json
import os
import random
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import safetensors_io  # noqa: E402
from train_prior import augmented_window, load_dataset  # noqa: E402
from train_video import prior_encoder  # noqa: E402


def principal_directions(mu, k):
    """(the top k principal directions of the rows of mu [N, d], unit rows [k, d]; the share of the variance
    each explains [k])."""
    centred = mu - mu.mean(0, keepdim=True)
    _, s, vt = torch.linalg.svd(centred.double(), full_matrices=False)
    share = s ** 2 / (s ** 2).sum()
    return vt[:k].float().contiguous(), share[:k].float()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dataset", required=True, help="`vmp dataset` folder (its training split)")
    ap.add_argument("--prior", required=True, help="model folder with the prior's motion_encoder.safetensors")
    ap.add_argument("--out", required=True, help="the .safetensors to write (tensor 'directions' [k, d])")
    ap.add_argument("--directions", type=int, default=16, help="k, how many directions")
    ap.add_argument("--windows", type=int, default=8192, help="training windows drawn")
    ap.add_argument("--frames", type=int, default=32, help="frames a window (capture's window)")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    encoder = prior_encoder(a.prior)
    clips, _, _, weights = load_dataset(a.dataset)
    cumulative = None if weights is None else list(itertools.accumulate(weights))  # as train_prior --draw weight
    mus = []
    with torch.no_grad():
        for start in range(0, a.windows, 512):
            n = min(512, a.windows - start)
            x = torch.stack([augmented_window(clips, a.frames, rng, cumulative) for _ in range(n)])
            mus.append(encoder(x, torch.ones(n, a.frames, dtype=torch.bool))[0])
    mu = torch.cat(mus)
    if not 0 < a.directions <= mu.shape[1]:
        sys.exit(f"fit_directions: --directions must be 1..{mu.shape[1]}")
    directions, share = principal_directions(mu, a.directions)
    meta = {"source": f"principal directions of the prior's latents ({os.path.normpath(a.prior)}) of {a.windows} "
                      f"{a.frames}-frame training windows of {os.path.normpath(a.dataset)}, seed {a.seed}",
            "variance_share": json.dumps([round(float(v), 5) for v in share]),
            "command": "vmp/reference/fit_directions.py " + " ".join(sys.argv[1:])}
    tmp = a.out + ".tmp"
    safetensors_io.save(tmp, {"directions": directions}, meta)
    os.replace(tmp, a.out)
    print(f"fit_directions: {a.directions} of {mu.shape[1]} directions, {float(share.sum()) * 100:.1f}% of the "
          f"variance of {a.windows} training latents -> {a.out}")


if __name__ == "__main__":
    main()
