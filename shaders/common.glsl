// SPDX-License-Identifier: MIT
// Conventions every vmp compute shader follows:
// - Workgroup size comes from specialization constants 100..102 (PipelineDesc::local_size).
// - A dispatch whose push constants are all zero does nothing: pipelines are warmed up that way at
//   load time (lavapipe compiles at the first dispatch), so element counts must gate every write.
// - 1-D grids may be folded into x*y by the host (grid_1d) past maxComputeWorkGroupCount[0]: use
//   vmp_group_index()/vmp_global_index() instead of gl_WorkGroupID.x/gl_GlobalInvocationID.x.
// - Read-only tensors are bound as uniform texel buffers where possible (16-byte fetches are the
//   cheapest load on lavapipe, docs/LAVAPIPE.md §3); outputs are storage buffers.
#ifndef VMP_COMMON_GLSL
#define VMP_COMMON_GLSL

#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 100, local_size_y_id = 101, local_size_z_id = 102) in;

uint vmp_group_index() { return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x; }
uint vmp_global_index() { return vmp_group_index() * gl_WorkGroupSize.x + gl_LocalInvocationID.x; }

// erf with |error| < 1.5e-7 (Abramowitz & Stegun 7.1.26); GLSL has no erf.
float vmp_erf(float x) {
  const float t = 1.0 / (1.0 + 0.3275911 * abs(x));
  const float y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t +
                         0.254829592) * t * exp(-x * x);
  return x < 0.0 ? -y : y;
}
vec4 vmp_erf(vec4 x) { return vec4(vmp_erf(x.x), vmp_erf(x.y), vmp_erf(x.z), vmp_erf(x.w)); }

// Epilogue choices fixed when the pipeline is made: specialization constants 0 and 1
// (kernels::epilogue_spec), folded by the driver's compiler. Mesa 22.3's lavapipe runs both sides of
// every branch, uniform ones too, so an activation chosen by a push constant made every output pay
// for GELU's erf and the sigmoid's exp, and an unused residual branch for its fetch (BlazePose full
// 35 -> 29 ms a crop). VMP_RUNTIME leaves the choice to the push constant given to vmp_act/vmp_flags.
#define VMP_RUNTIME 0xFFFFFFFFu
layout(constant_id = 0) const uint VMP_SPEC_ACT = VMP_RUNTIME;
layout(constant_id = 1) const uint VMP_SPEC_FLAGS = VMP_RUNTIME;
uint vmp_act(uint runtime) { return VMP_SPEC_ACT != VMP_RUNTIME ? VMP_SPEC_ACT : runtime; }
uint vmp_flags(uint runtime) { return VMP_SPEC_FLAGS != VMP_RUNTIME ? VMP_SPEC_FLAGS : runtime; }

// Activations fused into producers. Codes match kernels::Activation.
#define VMP_ACT_NONE 0u
#define VMP_ACT_RELU 1u
#define VMP_ACT_GELU 2u        // exact (erf) GELU, as torch.nn.functional.gelu
#define VMP_ACT_LEAKY_GAIN 3u  // (x >= 0 ? x : slope * x) * gain, StyleGAN's lrelu with gain sqrt(2)
#define VMP_ACT_RELU6 4u       // min(max(x, 0), 6): TFLite's RELU6
#define VMP_ACT_SIGMOID 5u     // 1 / (1 + exp(-x)): TFLite's LOGISTIC
vec4 vmp_activate(vec4 v, uint act, float slope, float gain) {
  if (act == VMP_ACT_RELU) return max(v, vec4(0.0));
  if (act == VMP_ACT_GELU) return 0.5 * v * (1.0 + vmp_erf(v * 0.70710678118654752));
  if (act == VMP_ACT_LEAKY_GAIN) return mix(v * slope, v, greaterThanEqual(v, vec4(0.0))) * gain;
  if (act == VMP_ACT_RELU6) return clamp(v, vec4(0.0), vec4(6.0));
  if (act == VMP_ACT_SIGMOID) return 1.0 / (1.0 + exp(-v));
  return v;
}

#endif
