#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A contact sheet of `vmp synth` views (view_*.npz): the middle frame of each, its true joints as red dots,
in a grid, written as a PNG (numpy and zlib only: no imaging library needed).

    python3 docs/figures/views_sheet.py VIEWS_DIR OUT.png [--columns 4]
"""
import argparse
import glob
import os
import struct
import sys
import zlib

import numpy as np


def write_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    tmp = path + ".partial.png"
    with open(tmp, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("views")
    ap.add_argument("out")
    ap.add_argument("--columns", type=int, default=4)
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.views, "view_*.npz")))
    if not files:
        sys.exit(f"views_sheet: no view_*.npz in {a.views}")
    tiles = []
    for f in files:
        d = np.load(f)
        t = d["images"].shape[0] // 2
        img = d["images"][t][..., ::-1].copy()  # BGR -> RGB
        S = img.shape[0]
        for x, y in (d["joints_2d"][t] + 1) * S / 2:
            u, v = int(round(x)), int(round(y))
            img[max(0, v - 1):v + 2, max(0, u - 1):u + 2] = (230, 30, 30)
        tiles.append(img)
    while len(tiles) % a.columns:
        tiles.append(np.full_like(tiles[0], 255))
    rows = [np.concatenate(tiles[i:i + a.columns], 1) for i in range(0, len(tiles), a.columns)]
    write_png(a.out, np.ascontiguousarray(np.concatenate(rows, 0)))
    print(f"views_sheet: wrote {a.out} ({len(files)} views)")


if __name__ == "__main__":
    main()
