# SPDX-License-Identifier: MIT
# One op per unit: kernels/<op>.cpp is the launcher, kernels/ref/<op>_ref.cpp its CPU reference.
add_library(vmp_kernels STATIC
  copy.cpp
  ref/copy_ref.cpp
  gemm.cpp
  ref/gemm_ref.cpp
  softmax.cpp
  ref/softmax_ref.cpp
  attention.cpp
  ref/attention_ref.cpp
  layernorm.cpp
  ref/layernorm_ref.cpp
  activation.cpp
  ref/activation_ref.cpp
  sequence_ops.cpp
  ref/sequence_ops_ref.cpp
  conv2d.cpp
  ref/conv2d_ref.cpp
  image_ops.cpp
  ref/image_ops_ref.cpp
  rotation.cpp
  ref/rotation_ref.cpp
  smpl.cpp
  ref/smpl_ref.cpp
  ops.cpp
  scaled_add.cpp
  ref/scaled_add_ref.cpp)
target_link_libraries(vmp_kernels PUBLIC vmp_engine vmp_shaders PRIVATE $<BUILD_INTERFACE:vmp_warnings>)
