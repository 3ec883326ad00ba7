#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Golden data from PyTorch for vmp's cross-checks: writes one safetensors file per case with the
weights (PyTorch state_dict names), the inputs and PyTorch's outputs.

  encoder_layer OUT.safetensors   nn.TransformerEncoderLayer (post-norm, GELU, dropout 0), seq-first as
                                  ACTOR uses it; vmp's batch-major input is x.transpose(0, 1).
"""
import os
import sys

import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "vmp", "reference"))
import safetensors_io  # noqa: E402


def encoder_layer(out):
    torch.manual_seed(7)
    B, T, C, H, F = 3, 11, 32, 4, 48
    layer = torch.nn.TransformerEncoderLayer(C, H, F, dropout=0.0, activation="gelu").eval()
    with torch.no_grad():  # non-trivial norms so a gamma/beta mix-up shows
        layer.norm1.weight.uniform_(0.5, 1.5)
        layer.norm1.bias.uniform_(-0.2, 0.2)
        layer.norm2.weight.uniform_(0.5, 1.5)
        layer.norm2.bias.uniform_(-0.2, 0.2)
    x = torch.randn(T, B, C)
    lengths = torch.tensor([T, T - 4, 1])
    padded = torch.arange(T)[None, :] >= lengths[:, None]  # True = ignored, PyTorch's key_padding_mask
    with torch.no_grad():
        y = layer(x, src_key_padding_mask=padded)
    tensors = {f"layer.{k}": v for k, v in layer.state_dict().items()}
    tensors["x"] = x.transpose(0, 1).contiguous()
    tensors["key_padding_mask"] = padded.float()
    tensors["y"] = y.transpose(0, 1).contiguous()
    safetensors_io.save(out, tensors, {"batch": B, "tokens": T, "d_model": C, "heads": H, "ff": F})


def hrnet_small(out):
    """HRNet with every op of W32 (all stages and modules, fuse layers, the head) at width 8 and a 64x64
    input, BN statistics randomised; vmp's tensors are NHWC, so inputs and features are permuted."""
    import hrnet

    torch.manual_seed(3)
    model = hrnet.HRNet(width=8, head=(8, 16, 32, 64)).eval()
    hrnet.randomize_batchnorm(model, seed=4)
    x = torch.randn(2, 3, 64, 64)
    with torch.no_grad():
        feats = model(x)
    tensors = dict(model.state_dict())
    tensors = {k: v for k, v in tensors.items() if not k.endswith("num_batches_tracked")}
    tensors["images"] = x.permute(0, 2, 3, 1).contiguous()
    for name, f in zip(("f8", "f16", "f32"), feats):
        tensors[name] = f.permute(0, 2, 3, 1).contiguous()
    safetensors_io.save(out, tensors, {"batch": 2, "height": 64, "width": 8})


if __name__ == "__main__":
    cases = {"encoder_layer": encoder_layer, "hrnet_small": hrnet_small}
    if len(sys.argv) != 3 or sys.argv[1] not in cases:
        sys.exit(f"usage: {sys.argv[0]} {'|'.join(cases)} OUT.safetensors")
    cases[sys.argv[1]](sys.argv[2])
