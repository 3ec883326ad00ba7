#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A motion with Gaussian noise added, as a stand-in for a jittery per-frame estimate:
    noisy_motion.py IN.npz OUT.npz [--rot 0.1] [--trans 0.02] [--seed 0]
--rot: std (radians) added to every axis-angle component of every joint; --trans: std (metres) on the
root translation. Everything else (betas, frame rate, gender) is copied."""
import argparse
import os

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--rot", type=float, default=0.1)
    ap.add_argument("--trans", type=float, default=0.02)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    d = dict(np.load(a.input))
    rng = np.random.default_rng(a.seed)
    d["poses"] = d["poses"] + rng.normal(0, a.rot, d["poses"].shape).astype(d["poses"].dtype)
    d["trans"] = d["trans"] + rng.normal(0, a.trans, d["trans"].shape).astype(d["trans"].dtype)
    tmp = a.output + ".partial.npz"
    np.savez(tmp, **d)
    os.replace(tmp, a.output)


if __name__ == "__main__":
    main()
