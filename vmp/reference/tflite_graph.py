# SPDX-License-Identifier: MIT
"""A converted TFLite model (BlazePose's landmark models and detector, written by `vmp convert-tflite`)
as a PyTorch module: the same graph the engine builds (vmp/landmarks/tflite_graph.h), from the same
weights file, node by node. It is the PyTorch peer `vmp_bench --torch` times BlazePose against, so it
is written the way a PyTorch user would port such a model: NCHW, nn.functional convolutions with the
TFLite padding made explicit, BatchNorm-free (the file's convolutions carry their bias).

The graph lives in the file's metadata ("graph", format vmp.tflite_graph/1): nodes in topological
order, each with its op (conv2d, depthwise_conv2d, scaled_add, upsample_bilinear, maxpool2d, reshape,
activation), inputs, output, output shape [N, H, W, C] and attributes. Only the nodes the requested
outputs need are kept, as the engine does (the segmentation and heatmap heads cost as much as the rest).

    net = TfliteGraph("vmp/data/landmarks/pose_landmark_full.safetensors", ["Identity", "Identity_1", "Identity_4"])
    landmarks, flag, world = net(images)  # images [N, 3, 256, 256] in [0, 1]
"""
import json

import numpy as np
import torch
import torch.nn.functional as F

import safetensors_io


def _activate(x, act):
    if act in (None, "", "none"):
        return x
    if act == "relu":
        return F.relu(x)
    if act == "relu6":
        return F.relu6(x)
    if act == "sigmoid":
        return torch.sigmoid(x)
    raise ValueError(f"tflite_graph: activation {act!r} is not one the converter writes")


def _pads(node, kernel, size, stride):
    """(before, after) zero padding of one spatial axis: the node's pad and pad_end (-1: as pad)."""
    before = int(node.get("numbers", {}).get("pad", kernel // 2))
    after = int(node.get("numbers", {}).get("pad_end", -1))
    return before, before if after < 0 else after


class TfliteGraph(torch.nn.Module):
    def __init__(self, path, outputs=None):
        super().__init__()
        tensors, meta = safetensors_io.load(path)
        if meta.get("format") != "vmp.tflite_graph/1":
            raise ValueError(f"{path}: not a converted TFLite model (no vmp.tflite_graph/1 metadata)")
        graph = json.loads(meta["graph"])
        self.inputs = [i["name"] for i in graph["inputs"]]
        self.outputs = list(outputs) if outputs else [o["name"] for o in graph["outputs"]]
        # Keep what the outputs need, walking the graph backwards.
        needed, nodes = set(self.outputs), []
        for node in reversed(graph["nodes"]):
            if node["output"] in needed:
                nodes.append(node)
                needed.update(node["inputs"])
        self.nodes = list(reversed(nodes))
        missing = set(self.outputs) - {n["output"] for n in self.nodes} - set(self.inputs)
        if missing:
            raise ValueError(f"{path}: no node writes {sorted(missing)}")
        self.weights = torch.nn.ParameterDict()
        for node in self.nodes:
            for name in node["inputs"][1:]:
                if name in tensors and name.replace(".", "_") not in self.weights:
                    w = torch.from_numpy(np.asarray(tensors[name], dtype=np.float32).copy())
                    if node["op"] == "depthwise_conv2d" and name.endswith(".weight"):
                        w = w.permute(2, 0, 1).unsqueeze(1).contiguous()  # [KH, KW, C] -> [C, 1, KH, KW]
                    self.weights[name.replace(".", "_")] = torch.nn.Parameter(w, requires_grad=False)

    def _weight(self, name):
        return self.weights[name.replace(".", "_")]

    def forward(self, *images):
        values = dict(zip(self.inputs, images))
        for node in self.nodes:
            op, ins, nums = node["op"], node["inputs"], node.get("numbers", {})
            act = node.get("strings", {}).get("act")
            x = values[ins[0]]
            if op in ("conv2d", "depthwise_conv2d"):
                w = self._weight(ins[1])
                b = self._weight(ins[2]) if len(ins) > 2 else None
                stride = int(nums.get("stride", 1))
                kh, kw = w.shape[2], w.shape[3]
                top, bottom = _pads(node, kh, x.shape[2], stride)
                left, right = _pads(node, kw, x.shape[3], stride)
                if top or bottom or left or right:
                    x = F.pad(x, (left, right, top, bottom))
                groups = w.shape[0] if op == "depthwise_conv2d" else 1
                y = _activate(F.conv2d(x, w, b, stride=stride, groups=groups), act)
            elif op == "scaled_add":
                y = _activate(nums.get("alpha", 1.0) * x + nums.get("beta", 1.0) * values[ins[1]], act)
            elif op == "upsample_bilinear":  # half-pixel centres: align_corners=False
                y = F.interpolate(x, size=tuple(node["shape"][1:3]), mode="bilinear", align_corners=False)
            elif op == "maxpool2d":
                k, stride = int(nums.get("kernel", 2)), int(nums.get("stride", 2))
                top, bottom = _pads(node, k, x.shape[2], stride)
                if top or bottom:
                    x = F.pad(x, (top, bottom, top, bottom), value=float("-inf"))
                y = F.max_pool2d(x, k, stride)
            elif op == "reshape":  # the graph's shapes are NHWC: flatten in that order
                y = x.permute(0, 2, 3, 1).reshape([x.shape[0]] + node["shape"][1:]) if x.dim() == 4 else x.reshape(
                    [x.shape[0]] + node["shape"][1:])
            elif op == "activation":
                y = _activate(x, act)
            else:
                raise ValueError(f"tflite_graph: node {node['name']}: op {op!r} is not supported here")
            values[node["output"]] = y
        out = [values[name] for name in self.outputs]
        return out[0] if len(out) == 1 else tuple(out)


# The landmark model's outputs the lifter reads (as vmp::landmarks::LandmarkModel computes them).
LANDMARK_OUTPUTS = ("Identity", "Identity_1", "Identity_4")  # 39 x 5 landmarks, the pose flag, 39 x 3 world points
