#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The PyTorch port of the converted landmark models (vmp/reference/tflite_graph.py, vmp_bench's
--torch peer for BlazePose) against the original TFLite runtime's goldens (tests/data/blazepose): on
every golden crop, landmarks within 0.05 px, world points within 1e-4 m and the pose flag within 1e-4,
the bounds the engine is held to. A peer that computed something else would time the wrong work.

    python3 tests/blazepose/torch_port_check.py [lite full heavy]
"""
import json
import os
import struct
import sys
import zlib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.join(HERE, "..", "..")
sys.path.insert(0, os.path.join(SOURCE, "vmp", "reference"))
import torch  # noqa: E402

import tflite_graph  # noqa: E402


def read_png_rgb(path):
    """An 8-bit RGB, non-interlaced PNG (the golden crops) as [H, W, 3] uint8."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or color != 2 or interlace:
                raise ValueError(f"{path}: only 8-bit RGB non-interlaced PNGs are read here")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + width * 3)
    out = np.zeros((height, width * 3), dtype=np.int32)
    for y in range(height):  # undo each row's filter (PNG spec, 9.2), 3 bytes per pixel
        kind, row = raw[y, 0], raw[y, 1:].astype(np.int32)
        up = out[y - 1] if y else np.zeros(width * 3, dtype=np.int32)
        if kind in (0, 2):
            out[y] = (row + (up if kind == 2 else 0)) & 255
            continue
        line = np.zeros(width * 3, dtype=np.int32)
        for x in range(width * 3):
            a = line[x - 3] if x >= 3 else 0
            c = up[x - 3] if x >= 3 else 0
            b = up[x]
            if kind == 1:
                pred = a
            elif kind == 3:
                pred = (a + b) // 2
            else:  # Paeth
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            line[x] = (row[x] + pred) & 255
        out[y] = line
    return out.reshape(height, width, 3).astype(np.uint8)


def main():
    models = sys.argv[1:] or ["lite", "full"]
    failed = False
    for name in models:
        weights = os.path.join(SOURCE, "vmp", "data", "landmarks", f"pose_landmark_{name}.safetensors")
        if not os.path.exists(weights):
            print(f"{name}: {weights} is not there (heavy is not shipped; convert it with vmp convert-tflite)")
            failed = True
            continue
        goldens = json.load(open(os.path.join(SOURCE, "tests", "data", "blazepose", f"goldens_{name}.json")))
        net = tflite_graph.TfliteGraph(weights, tflite_graph.LANDMARK_OUTPUTS).eval()
        worst = {"landmarks": 0.0, "world": 0.0, "flag": 0.0}
        for crop in goldens["crops"]:
            image = read_png_rgb(os.path.join(SOURCE, "tests", "data", "blazepose", crop["file"]))
            x = torch.from_numpy(image.astype(np.float32) / 255.0).permute(2, 0, 1).unsqueeze(0)
            with torch.no_grad():
                landmarks, flag, world = net(x)
            worst["landmarks"] = max(worst["landmarks"], float((landmarks[0] - torch.tensor(crop["landmarks"])).abs().max()))
            worst["world"] = max(worst["world"], float((world[0] - torch.tensor(crop["world"])).abs().max()))
            worst["flag"] = max(worst["flag"], abs(float(flag.flatten()[0]) - crop["pose_flag"]))
        ok = worst["landmarks"] <= 0.05 and worst["world"] <= 1e-4 and worst["flag"] <= 1e-4
        failed |= not ok
        print(f"{name}: {len(goldens['crops'])} crops, largest difference from the original runtime: landmarks "
              f"{worst['landmarks']:.2e} px, world {worst['world']:.2e} m, flag {worst['flag']:.2e} "
              f"({'ok' if ok else 'FAILED: bounds 0.05 px, 1e-4 m, 1e-4'})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
