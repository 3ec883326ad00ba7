# SPDX-License-Identifier: MIT
"""Evaluation metrics of docs/MODEL.md §7 (VIBE's lib/core/evaluate.py and lib/utils/eval_utils.py),
on tensors [frames, points, 3]; vmp/motion/metrics.h computes the same in C++ (tests compare the two).
Units are the inputs' (metres * 1000 for mm)."""
import torch


def root_aligned(x, root):
    """x with the mean of points `root` subtracted per frame (LSP hips [2, 3]; SMPL pelvis [0])."""
    return x - x[:, root].mean(dim=1, keepdim=True) if root else x


def mpjpe(pred, gt, root=(0,)):
    return (root_aligned(pred, list(root)) - root_aligned(gt, list(root))).norm(dim=-1).mean()


def similarity_transform(S1, S2):
    """S1 moved onto S2 per frame by scale, rotation (reflection fixed) and translation: VIBE's
    batch_compute_similarity_transform_torch, with points as rows."""
    X1, X2 = S1.transpose(1, 2), S2.transpose(1, 2)  # [T, 3, N]
    mu1, mu2 = X1.mean(dim=2, keepdim=True), X2.mean(dim=2, keepdim=True)
    A1, A2 = X1 - mu1, X2 - mu2
    var1 = (A1 ** 2).sum(dim=(1, 2))
    K = A1 @ A2.transpose(1, 2)
    U, s, V = torch.svd(K)
    Z = torch.eye(3, dtype=S1.dtype).repeat(S1.shape[0], 1, 1)
    Z[:, -1, -1] *= torch.sign(torch.det(U @ V.transpose(1, 2)))
    R = V @ Z @ U.transpose(1, 2)
    scale = torch.diagonal(R @ K, dim1=1, dim2=2).sum(dim=1) / var1
    t = mu2 - scale[:, None, None] * (R @ mu1)
    return (scale[:, None, None] * (R @ X1) + t).transpose(1, 2)


def pa_mpjpe(pred, gt):
    return (similarity_transform(pred, gt) - gt).norm(dim=-1).mean()


def accel_error(pred, gt):
    """Mean over frames 1..T-2 and points of |a_pred - a_gt|, a = x[t-1] - 2 x[t] + x[t+1]."""
    if pred.shape[0] < 3:
        return torch.zeros((), dtype=pred.dtype)
    a = lambda x: x[:-2] - 2 * x[1:-1] + x[2:]  # noqa: E731
    return (a(pred) - a(gt)).norm(dim=-1).mean()


def accel(x):
    return accel_error(x, torch.zeros_like(x))


def mpvpe(pred_verts, gt_verts):
    return (pred_verts - gt_verts).norm(dim=-1).mean()


def apd(samples):
    """Average pairwise distance of K samples [K, ...], each flattened (DLow's compute_diversity)."""
    K = samples.shape[0]
    if K < 2:
        return torch.zeros((), dtype=samples.dtype)
    flat = samples.reshape(K, -1)
    d = torch.cdist(flat, flat)
    return d[torch.triu(torch.ones(K, K, dtype=torch.bool), diagonal=1)].mean()
