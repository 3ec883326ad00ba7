// SPDX-License-Identifier: MIT
// Conventions every vmp compute shader follows:
// - Workgroup size comes from specialization constants 100..102 (PipelineDesc::local_size).
// - A dispatch whose push constants are all zero does nothing: pipelines are warmed up that way at
//   load time (lavapipe compiles at the first dispatch), so element counts must gate every write.
// - 1-D grids may be folded into x*y by the host (grid_1d) past maxComputeWorkGroupCount[0]: use
//   vmp_group_index()/vmp_global_index() instead of gl_WorkGroupID.x/gl_GlobalInvocationID.x.
// - Read-only tensors are bound as uniform texel buffers where possible (16-byte fetches are the
//   cheapest load on lavapipe, spec/LAVAPIPE.md §3); outputs are storage buffers.
#ifndef VMP_COMMON_GLSL
#define VMP_COMMON_GLSL

#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 100, local_size_y_id = 101, local_size_z_id = 102) in;

uint vmp_group_index() { return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; }
uint vmp_global_index() { return vmp_group_index() * gl_WorkGroupSize.x + gl_LocalInvocationID.x; }

#endif
