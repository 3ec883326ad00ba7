# SPDX-License-Identifier: MIT
"""BlazePose GHUM's 33 landmarks placed on the body model, for the landmark lifter's geometric views
(train_landmarks.py). Each point rides on one bone: its rest position is a joint of the body (with its
shape) plus a fixed offset in the rest pose (metres; +x the body's left, +y up, +z forward), and it is posed
with that bone's transform. The face points ride on the head, the hand points on the wrist, heel and toe on
the ankle and foot; the hips on the pelvis. The offsets fit the synthetic stand-in body's proportions (head
joint 1.56 m, wrists at 0.70 m from the centre, feet 0.10 m forward); what a real detector puts elsewhere is
learnt from BlazePose's own outputs on rendered views (their residuals)."""
import torch

# BlazePose's landmark order (mediapipe pose_landmark): name, the bone it rides on, the joint its rest
# position starts from, the offset from that joint.
LANDMARKS = [
    ("nose", 15, 15, (0.0, 0.07, 0.10)),
    ("left_eye_inner", 15, 15, (0.015, 0.10, 0.085)), ("left_eye", 15, 15, (0.033, 0.10, 0.08)),
    ("left_eye_outer", 15, 15, (0.05, 0.10, 0.07)),
    ("right_eye_inner", 15, 15, (-0.015, 0.10, 0.085)), ("right_eye", 15, 15, (-0.033, 0.10, 0.08)),
    ("right_eye_outer", 15, 15, (-0.05, 0.10, 0.07)),
    ("left_ear", 15, 15, (0.08, 0.08, 0.0)), ("right_ear", 15, 15, (-0.08, 0.08, 0.0)),
    ("mouth_left", 15, 15, (0.025, 0.03, 0.09)), ("mouth_right", 15, 15, (-0.025, 0.03, 0.09)),
    ("left_shoulder", 16, 16, (0.0, 0.0, 0.0)), ("right_shoulder", 17, 17, (0.0, 0.0, 0.0)),
    ("left_elbow", 18, 18, (0.0, 0.0, 0.0)), ("right_elbow", 19, 19, (0.0, 0.0, 0.0)),
    ("left_wrist", 20, 20, (0.0, 0.0, 0.0)), ("right_wrist", 21, 21, (0.0, 0.0, 0.0)),
    ("left_pinky", 20, 20, (0.10, 0.0, -0.03)), ("right_pinky", 21, 21, (-0.10, 0.0, -0.03)),
    ("left_index", 20, 20, (0.11, 0.0, 0.03)), ("right_index", 21, 21, (-0.11, 0.0, 0.03)),
    ("left_thumb", 20, 20, (0.06, -0.01, 0.05)), ("right_thumb", 21, 21, (-0.06, -0.01, 0.05)),
    ("left_hip", 0, 1, (0.0, 0.0, 0.0)), ("right_hip", 0, 2, (0.0, 0.0, 0.0)),
    ("left_knee", 4, 4, (0.0, 0.0, 0.0)), ("right_knee", 5, 5, (0.0, 0.0, 0.0)),
    ("left_ankle", 7, 7, (0.0, 0.0, 0.0)), ("right_ankle", 8, 8, (0.0, 0.0, 0.0)),
    ("left_heel", 7, 7, (0.0, -0.06, -0.06)), ("right_heel", 8, 8, (0.0, -0.06, -0.06)),
    ("left_foot_index", 10, 10, (0.0, -0.01, 0.08)), ("right_foot_index", 11, 11, (0.0, -0.01, 0.08)),
]
BONE = torch.tensor([b for _, b, _, _ in LANDMARKS])
ANCHOR = torch.tensor([a for _, _, a, _ in LANDMARKS])
OFFSET = torch.tensor([o for _, _, _, o in LANDMARKS])
LEFT_HIP, RIGHT_HIP = 23, 24

# BlazePose points that are SMPL joints (the direct comparison of its world points): BlazePose index ->
# SMPL joint. SMPL's pelvis (0) is scored against the midpoint of BlazePose's hips.
TO_SMPL = {23: 1, 24: 2, 25: 4, 26: 5, 27: 7, 28: 8, 11: 16, 12: 17, 13: 18, 14: 19, 15: 20, 16: 21}


def landmarks_3d(body, rotmats, betas):
    """rotmats [N, 24, 3, 3], betas [N, S] -> the 33 points posed without translation [N, 33, 3] (the frame
    the rotations are in; the root turns about the rest pelvis, as Body.forward poses)."""
    J, G_R, G_t = body.bones(rotmats, betas)
    rest = J[:, ANCHOR] + OFFSET[None]                          # [N, 33, 3]
    local = rest - J[:, BONE]
    return (G_R[:, BONE] @ local[..., None])[..., 0] + G_t[:, BONE]


def hips_centred(points):
    """World points as BlazePose gives them: centred on the midpoint of its hips [..., 33, 3]."""
    return points - (points[..., LEFT_HIP:LEFT_HIP + 1, :] + points[..., RIGHT_HIP:RIGHT_HIP + 1, :]) / 2
