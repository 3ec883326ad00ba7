# SPDX-License-Identifier: MIT
# Every shader variant the project ships; see cmake/shaders.cmake.
vmp_shader(NAME scaled_add SOURCE scaled_add.comp)
vmp_shader(NAME copy SOURCE copy.comp)
vmp_shader(NAME fma_peak SOURCE fma_peak.comp)
# GEMM: subgroup variants by subgroup size (TM rows per subgroup) x B layout x ragged K, and a
# portable fallback. Layout and raggedness are -D variants because spec constants made lavapipe's
# inner loop slower (see gemm.comp).
foreach(sgs_tm IN ITEMS "8;16" "16;32" "32;32")
  list(GET sgs_tm 0 sgs)
  list(GET sgs_tm 1 tm)
  foreach(layout IN ITEMS nk kn)
    set(kn 0)
    if(layout STREQUAL "kn")
      set(kn 1)
    endif()
    vmp_shader(NAME gemm_sg${sgs}_${layout} SOURCE gemm.comp DEFINES SGS=${sgs} TM=${tm} B_KN=${kn}u K_RAGGED=0u)
    vmp_shader(NAME gemm_sg${sgs}_${layout}_ragged SOURCE gemm.comp DEFINES SGS=${sgs} TM=${tm} B_KN=${kn}u K_RAGGED=1u)
  endforeach()
endforeach()
vmp_shader(NAME gemm_simple SOURCE gemm_simple.comp)
vmp_shader(NAME softmax SOURCE softmax.comp)
vmp_shader(NAME layernorm SOURCE layernorm.comp)
vmp_shader(NAME activation SOURCE activation.comp)
vmp_shader(NAME add_broadcast SOURCE add_broadcast.comp)
vmp_shader(NAME reparameterize SOURCE reparameterize.comp)
vmp_shader(NAME masked_mean SOURCE masked_mean.comp)
vmp_shader(NAME copy_rows SOURCE copy_rows.comp)


# conv2d: the GEMM core with an implicit im2col A, by subgroup size x ragged input channels.
foreach(sgs_tm IN ITEMS "8;16" "16;32" "32;32")
  list(GET sgs_tm 0 sgs)
  list(GET sgs_tm 1 tm)
  vmp_shader(NAME conv2d_sg${sgs} SOURCE conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=0u)
  vmp_shader(NAME conv2d_sg${sgs}_ragged SOURCE conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=1u)
endforeach()
vmp_shader(NAME conv2d_simple SOURCE conv2d_simple.comp)

vmp_shader(NAME upsample_add SOURCE upsample_add.comp)
vmp_shader(NAME avgpool SOURCE avgpool.comp)
vmp_shader(NAME layout_convert SOURCE layout_convert.comp)
vmp_shader(NAME image_to_tensor SOURCE image_to_tensor.comp)
vmp_shader(NAME rotation SOURCE rotation.comp)
vmp_shader(NAME smpl_fk SOURCE smpl_fk.comp)
vmp_shader(NAME smpl_skin SOURCE smpl_skin.comp)
vmp_shader(NAME smpl_regress SOURCE smpl_regress.comp)
vmp_shader(NAME gate_mix SOURCE gate_mix.comp)

vmp_shader_library(vmp_shaders)
