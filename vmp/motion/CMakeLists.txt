# SPDX-License-Identifier: MIT
# Motions on the host: clips loaded, saved, resampled and turned into the model's features,
# CMU skeletons retargeted onto SMPL, SMPL written as BVH and as glTF, pose metrics and clip windows.
# No Vulkan.
vmp_library(vmp_motion SOURCES asf_motion.cpp clips.cpp dataset.cpp clip_windows.cpp motion_kind.cpp gltf.cpp metrics.cpp rectify_guard.cpp posed_joints.cpp retarget.cpp rigs.cpp skinned_motion.cpp smpl_bvh.cpp
            PUBLIC vmp_body vmp_io vmp_math PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(vmp_motion PRIVATE ${VMP_VERSION_INCLUDE_DIR})
