# SPDX-License-Identifier: MIT
"""HRNet-W32 backbone with the classification head's multi-resolution features, the VMP video
encoder's image backbone (docs/MODEL.md §6). Written from the spec; module names follow the public
HRNet classification model's state_dict, so its checkpoints load as is.

forward(images [N, 3, H, W]) -> (f8, f16, f32): the fused head sums at 1/8, 1/16 and 1/32 of the
input (256, 512 and 1024 channels for W32 at its default head widths).
"""
import torch
from torch import nn


def _bn(c):
    return nn.BatchNorm2d(c, momentum=0.1)


class BasicBlock(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.conv1 = nn.Conv2d(c, c, 3, 1, 1, bias=False)
        self.bn1 = _bn(c)
        self.conv2 = nn.Conv2d(c, c, 3, 1, 1, bias=False)
        self.bn2 = _bn(c)

    def forward(self, x):
        y = torch.relu(self.bn1(self.conv1(x)))
        return torch.relu(self.bn2(self.conv2(y)) + x)


class Bottleneck(nn.Module):
    def __init__(self, c_in, planes):
        super().__init__()
        out = planes * 4
        self.conv1 = nn.Conv2d(c_in, planes, 1, bias=False)
        self.bn1 = _bn(planes)
        self.conv2 = nn.Conv2d(planes, planes, 3, 1, 1, bias=False)
        self.bn2 = _bn(planes)
        self.conv3 = nn.Conv2d(planes, out, 1, bias=False)
        self.bn3 = _bn(out)
        self.downsample = nn.Sequential(nn.Conv2d(c_in, out, 1, bias=False), _bn(out)) if c_in != out else None

    def forward(self, x):
        y = torch.relu(self.bn1(self.conv1(x)))
        y = torch.relu(self.bn2(self.conv2(y)))
        y = self.bn3(self.conv3(y))
        return torch.relu(y + (self.downsample(x) if self.downsample is not None else x))


class Module(nn.Module):
    """One multi-resolution module: 4 BasicBlocks per branch, then every branch fused into every other."""

    def __init__(self, widths):
        super().__init__()
        nb = len(widths)
        self.branches = nn.ModuleList(nn.Sequential(*[BasicBlock(c) for _ in range(4)]) for c in widths)
        fuse = []
        for i in range(nb):
            row = []
            for j in range(nb):
                if j > i:
                    row.append(nn.Sequential(nn.Conv2d(widths[j], widths[i], 1, bias=False), _bn(widths[i]),
                                             nn.Upsample(scale_factor=2 ** (j - i), mode="nearest")))
                elif j == i:
                    row.append(None)
                else:
                    steps = []
                    for k in range(i - j):
                        last = k == i - j - 1
                        c_out = widths[i] if last else widths[j]
                        layers = [nn.Conv2d(widths[j], c_out, 3, 2, 1, bias=False), _bn(c_out)]
                        if not last:
                            layers.append(nn.ReLU())
                        steps.append(nn.Sequential(*layers))
                    row.append(nn.Sequential(*steps))
            fuse.append(nn.ModuleList(row))
        self.fuse_layers = nn.ModuleList(fuse)

    def forward(self, xs):
        xs = [b(x) for b, x in zip(self.branches, xs)]
        out = []
        for i, row in enumerate(self.fuse_layers):
            y = xs[0] if i == 0 else row[0](xs[0])
            for j in range(1, len(xs)):
                y = y + (xs[j] if i == j else row[j](xs[j]))
            out.append(torch.relu(y))
        return out


def _new_branch(c_in, c_out):
    return nn.Sequential(nn.Sequential(nn.Conv2d(c_in, c_out, 3, 2, 1, bias=False), _bn(c_out), nn.ReLU()))


class HRNet(nn.Module):
    def __init__(self, width=32, head=(32, 64, 128, 256), modules=(1, 4, 3)):
        super().__init__()
        w = [width, 2 * width, 4 * width, 8 * width]
        self.conv1 = nn.Conv2d(3, 64, 3, 2, 1, bias=False)
        self.bn1 = _bn(64)
        self.conv2 = nn.Conv2d(64, 64, 3, 2, 1, bias=False)
        self.bn2 = _bn(64)
        self.layer1 = nn.Sequential(Bottleneck(64, 64), *[Bottleneck(256, 64) for _ in range(3)])
        self.transition1 = nn.ModuleList([nn.Sequential(nn.Conv2d(256, w[0], 3, 1, 1, bias=False), _bn(w[0]), nn.ReLU()),
                                          _new_branch(256, w[1])])
        self.stage2 = nn.Sequential(*[Module(w[:2]) for _ in range(modules[0])])
        self.transition2 = nn.ModuleList([None, None, _new_branch(w[1], w[2])])
        self.stage3 = nn.Sequential(*[Module(w[:3]) for _ in range(modules[1])])
        self.transition3 = nn.ModuleList([None, None, None, _new_branch(w[2], w[3])])
        self.stage4 = nn.Sequential(*[Module(w) for _ in range(modules[2])])
        self.incre_modules = nn.ModuleList(nn.Sequential(Bottleneck(w[i], head[i])) for i in range(4))
        self.downsamp_modules = nn.ModuleList(
            nn.Sequential(nn.Conv2d(head[i] * 4, head[i + 1] * 4, 3, 2, 1, bias=True), _bn(head[i + 1] * 4), nn.ReLU())
            for i in range(3))

    def branches(self, x):
        """The four parallel branches after stage 4, at 1/4, 1/8, 1/16 and 1/32 of the input (w, 2w, 4w, 8w
        channels): what a keypoint-heatmap head reads (train_keypoints.py), before the classification head."""
        x = torch.relu(self.bn1(self.conv1(x)))
        x = torch.relu(self.bn2(self.conv2(x)))
        x = self.layer1(x)
        ys = self.stage2([t(x) for t in self.transition1])
        ys = self.stage3(ys + [self.transition2[2](ys[-1])])
        return self.stage4(ys + [self.transition3[3](ys[-1])])

    def forward(self, x):
        ys = self.branches(x)
        y = self.incre_modules[0](ys[0])
        feats = []
        for i in range(3):
            y = self.incre_modules[i + 1](ys[i + 1]) + self.downsamp_modules[i](y)
            feats.append(y)
        return tuple(feats)


def randomize_batchnorm(model, seed=0):
    """Non-trivial BN statistics and affine terms, so that folding mistakes show in a comparison."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, nn.BatchNorm2d):
                n = m.num_features
                m.weight.copy_(torch.rand(n, generator=g) * 0.5 + 0.75)
                m.bias.copy_(torch.randn(n, generator=g) * 0.1)
                m.running_mean.copy_(torch.randn(n, generator=g) * 0.1)
                m.running_var.copy_(torch.rand(n, generator=g) * 0.5 + 0.75)
