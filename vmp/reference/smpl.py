# SPDX-License-Identifier: MIT
"""SMPL forward in PyTorch, written from docs/MODEL.md §1.2 (smplx's lbs order and conventions), and
the ACTOR-convention 6D rotations of §2 A. Works in any dtype; the cross-checks use float64.

smpl_forward(body, rotmats [B, 24, 3, 3], betas [B, S], trans [B, 3]) -> (verts [B, V, 3], joints [B, 24, 3])
"""
import torch


def rot6d_to_matrix(d6):
    """pytorch3d/ACTOR: the two contiguous triples are rows; Gram-Schmidt; third row = cross product."""
    a1, a2 = d6[..., 0:3], d6[..., 3:6]
    b1 = torch.nn.functional.normalize(a1, dim=-1)
    b2 = torch.nn.functional.normalize(a2 - (b1 * a2).sum(-1, keepdim=True) * b1, dim=-1)
    b3 = torch.cross(b1, b2, dim=-1)
    return torch.stack((b1, b2, b3), dim=-2)


def axis_angle_to_matrix(aa):
    """smplx's batch_rodrigues: theta = |r + 1e-8|, R = I + sin K + (1 - cos) K^2."""
    theta = torch.norm(aa + 1e-8, dim=-1, keepdim=True)
    u = aa / theta
    x, y, z = u.unbind(-1)
    zero = torch.zeros_like(x)
    K = torch.stack((zero, -z, y, z, zero, -x, -y, x, zero), dim=-1).reshape(*aa.shape[:-1], 3, 3)
    eye = torch.eye(3, dtype=aa.dtype).expand_as(K)
    s, c = torch.sin(theta)[..., None], torch.cos(theta)[..., None]
    return eye + s * K + (1 - c) * (K @ K)


def smpl_forward(body, rotmats, betas, trans):
    B = rotmats.shape[0]
    v_template, shapedirs, posedirs = body["v_template"], body["shapedirs"], body["posedirs"]
    J_regressor, weights, parents = body["J_regressor"], body["weights"], body["parents"]
    V = v_template.shape[0]
    v_shaped = v_template[None] + torch.einsum("bl,mkl->bmk", betas, shapedirs)
    J = torch.einsum("jv,bvk->bjk", J_regressor, v_shaped)
    eye = torch.eye(3, dtype=rotmats.dtype)
    pose_feature = (rotmats[:, 1:] - eye).reshape(B, 207)
    v_posed = v_shaped + (pose_feature @ posedirs.reshape(V * 3, 207).T).reshape(B, V, 3)
    G_R, G_t = [rotmats[:, 0]], [J[:, 0]]
    for i in range(1, 24):
        p = int(parents[i])
        G_R.append(G_R[p] @ rotmats[:, i])
        G_t.append((G_R[p] @ (J[:, i] - J[:, p])[..., None])[..., 0] + G_t[p])
    G_R, G_t = torch.stack(G_R, 1), torch.stack(G_t, 1)
    A_t = G_t - (G_R @ J[..., None])[..., 0]
    T_R = torch.einsum("vj,bjrc->bvrc", weights, G_R)
    T_t = torch.einsum("vj,bjr->bvr", weights, A_t)
    verts = (T_R @ v_posed[..., None])[..., 0] + T_t + trans[:, None]
    return verts, G_t + trans[:, None]
