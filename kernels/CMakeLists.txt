# SPDX-License-Identifier: MIT
# The kernels, one unit each. A unit is
#   kernels/<unit>.{h,cpp}        the launchers and, beside them, their graph-op adapters
#   kernels/ref/<unit>_ref.cpp    the CPU reference, in double
#   shaders/<shader>.comp         its compute shaders (embedded as shaders::<shader>)
#   tests/test_<...>.cpp          its test against the reference; test_ops runs every graph op
# and one call here adds all of it:
#   vmp_kernel(<unit> [GRAPH_OPS] [SHADERS <shader>...])
# GRAPH_OPS: the unit defines register_<unit>_ops(engine::OpRegistry&), which register_ops() calls.
# Shader variants built with -D defines (GEMM and conv2d tiles) are declared just above their unit
# with vmp_shader() (cmake/shaders.cmake); launchers find a variant by name (shaders::find).
set(VMP_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(VMP_KERNEL_SOURCES "")
set(VMP_GRAPH_OP_UNITS "")

function(vmp_kernel unit)
  cmake_parse_arguments(K "GRAPH_OPS" "" "SHADERS" ${ARGN})
  set(sources ${unit}.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ref/${unit}_ref.cpp)
    list(APPEND sources ref/${unit}_ref.cpp)
  endif()
  foreach(shader IN LISTS K_SHADERS)
    vmp_shader(NAME ${shader} SOURCE ${VMP_SHADER_DIR}/${shader}.comp)
  endforeach()
  set(VMP_KERNEL_SOURCES ${VMP_KERNEL_SOURCES} ${sources} PARENT_SCOPE)
  if(K_GRAPH_OPS)
    set(VMP_GRAPH_OP_UNITS ${VMP_GRAPH_OP_UNITS} ${unit} PARENT_SCOPE)
  endif()
endfunction()

vmp_kernel(scaled_add GRAPH_OPS SHADERS scaled_add)
vmp_kernel(copy GRAPH_OPS SHADERS copy)
vmp_kernel(activation GRAPH_OPS SHADERS activation)

# GEMM: subgroup variants by subgroup size (TM rows per subgroup) x B layout x ragged K, and a
# portable fallback. Layout and raggedness are -D variants because spec constants made lavapipe's
# inner loop slower (see gemm.comp).
# The tile sizes below reach the launchers through generated/shader_tiles.h (end of this file), so
# each is written once.
set(VMP_GEMM_TILES 8:16 16:32 32:32)  # subgroup size:TM rows (gemm.comp and conv2d.comp)
set(VMP_CONV_SHORT_ROWS 4 16)  # conv2d's short tiles (rows), each built where below the GEMM's TM
foreach(tile IN LISTS VMP_GEMM_TILES)
  string(REPLACE ":" ";" sgs_tm ${tile})
  list(GET sgs_tm 0 sgs)
  list(GET sgs_tm 1 tm)
  foreach(layout IN ITEMS nk kn)
    set(kn 0)
    if(layout STREQUAL "kn")
      set(kn 1)
    endif()
    vmp_shader(NAME gemm_sg${sgs}_${layout} SOURCE ${VMP_SHADER_DIR}/gemm.comp DEFINES SGS=${sgs} TM=${tm} B_KN=${kn}u K_RAGGED=0u)
    vmp_shader(NAME gemm_sg${sgs}_${layout}_ragged SOURCE ${VMP_SHADER_DIR}/gemm.comp DEFINES SGS=${sgs} TM=${tm} B_KN=${kn}u K_RAGGED=1u)
  endforeach()
endforeach()
vmp_kernel(gemm GRAPH_OPS SHADERS gemm_simple)

vmp_kernel(softmax GRAPH_OPS SHADERS softmax)
# Fused attention: by subgroup size (TM query rows) x column groups of 4 * SGS head channels, each
# with 4 or 2 keys a lane (_k2: at most 2 * SGS keys); and for heads of at most 2 * SGS channels one
# group of 2 channels a lane (_c2), again with 4 or 2 keys a lane.
set(VMP_ATTENTION_TILES 8:16 16:32 32:32)
set(VMP_ATTENTION_COLUMN_GROUPS 2)  # variants dg1 .. dgN: head_dim <= N * 4 * SGS
foreach(tile IN LISTS VMP_ATTENTION_TILES)
  string(REPLACE ":" ";" sgs_tm ${tile})
  list(GET sgs_tm 0 sgs)
  list(GET sgs_tm 1 tm)
  foreach(kpl 4 2)
    set(keys "")
    if(kpl EQUAL 2)
      set(keys "_k2")
    endif()
    foreach(dg RANGE 1 ${VMP_ATTENTION_COLUMN_GROUPS})
      vmp_shader(NAME attention_fused_sg${sgs}_dg${dg}${keys} SOURCE ${VMP_SHADER_DIR}/attention_fused.comp
                 DEFINES SGS=${sgs} TM=${tm} DG=${dg} KPL=${kpl} CPL=4)
    endforeach()
    vmp_shader(NAME attention_fused_sg${sgs}_dg1${keys}_c2 SOURCE ${VMP_SHADER_DIR}/attention_fused.comp
               DEFINES SGS=${sgs} TM=${tm} DG=1 KPL=${kpl} CPL=2)
  endforeach()
endforeach()
vmp_kernel(attention GRAPH_OPS)  # the fused shader above, and the GEMM and softmax launchers
vmp_kernel(layernorm GRAPH_OPS SHADERS layernorm)
vmp_kernel(sequence GRAPH_OPS SHADERS add_broadcast reparameterize masked_mean copy_rows gate_mix)

# conv2d: the GEMM core with an implicit im2col A, by subgroup size x ragged input channels x narrow
# output (Cout <= 2 * SGS: two half-subgroups on their own pixels). The GEMM's tiles, and short ones
# (TM = 4 or 16 rows, where smaller than the GEMM's) for layers of at most that many output pixels:
# BlazePose's tail at 4x4, 2x2 and 1x1, where a 32-row tile would multiply-add 2-32x the work.
foreach(tile IN LISTS VMP_GEMM_TILES)
  string(REPLACE ":" ";" sgs_tm ${tile})
  list(GET sgs_tm 0 sgs)
  list(GET sgs_tm 1 tm)
  vmp_shader(NAME conv2d_sg${sgs} SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=0u)
  vmp_shader(NAME conv2d_sg${sgs}_ragged SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=1u)
  vmp_shader(NAME conv2d_sg${sgs}_narrow SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=0u NARROW=1u)
  vmp_shader(NAME conv2d_sg${sgs}_narrow_ragged SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${tm} C_RAGGED=1u NARROW=1u)
  foreach(rows IN LISTS VMP_CONV_SHORT_ROWS)
    if(rows LESS tm)
      vmp_shader(NAME conv2d_sg${sgs}_rows${rows} SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${rows} C_RAGGED=0u)
      vmp_shader(NAME conv2d_sg${sgs}_narrow_rows${rows} SOURCE ${VMP_SHADER_DIR}/conv2d.comp DEFINES SGS=${sgs} TM=${rows} C_RAGGED=0u NARROW=1u)
    endif()
  endforeach()
endforeach()
vmp_kernel(winograd SHADERS winograd_input winograd_output)
vmp_kernel(resize GRAPH_OPS SHADERS upsample_bilinear)
vmp_kernel(keypoints GRAPH_OPS SHADERS heatmap_keypoints)
vmp_kernel(conv2d GRAPH_OPS SHADERS conv2d_simple)
set(VMP_DW_ROWS 4)
set(VMP_DW_PIX 4)
# depthwise: unrolled variants for BlazePose's kernels (3x3 and 5x5 at stride 1 and 2), and the general kernel.
foreach(k IN ITEMS 3 5)
  foreach(st IN ITEMS 1 2)
    vmp_shader(NAME depthwise_conv2d_k${k}_s${st} SOURCE ${VMP_SHADER_DIR}/depthwise_conv2d.comp
               DEFINES KS=${k}u ST=${st}u PIX=${VMP_DW_PIX}u ROWS=${VMP_DW_ROWS}u)
  endforeach()
endforeach()
vmp_kernel(depthwise GRAPH_OPS SHADERS depthwise_conv2d)
vmp_kernel(pool GRAPH_OPS SHADERS maxpool2d)
vmp_kernel(pad GRAPH_OPS SHADERS pad)
vmp_kernel(relayout GRAPH_OPS SHADERS depth_to_space reshape)  # the person detector
vmp_kernel(crop GRAPH_OPS SHADERS crop_image)  # BlazePose's inputs: rotated regions, the letterbox

vmp_kernel(image GRAPH_OPS SHADERS upsample_add avgpool layout_convert image_to_tensor)
vmp_kernel(rotation SHADERS rotation)                        # used by the body layer, not by graphs
vmp_kernel(smpl SHADERS smpl_fk smpl_skin smpl_regress)      # the SMPL body layer

# vmp_bench's FMA ceiling: a shader, not a kernel.
vmp_shader(NAME fma_peak SOURCE ${VMP_SHADER_DIR}/fma_peak.comp)
vmp_shader_library(vmp_shaders)

# register_ops(): every GRAPH_OPS unit's registration, in the order of the calls above.
set(decls "")
set(calls "")
foreach(unit IN LISTS VMP_GRAPH_OP_UNITS)
  string(APPEND decls "void register_${unit}_ops(engine::OpRegistry& registry);\n")
  string(APPEND calls "  register_${unit}_ops(registry);\n")
endforeach()
set(registry_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/ops_registry.cpp)
file(CONFIGURE OUTPUT ${registry_cpp} CONTENT
"// Generated by kernels/CMakeLists.txt from its vmp_kernel(... GRAPH_OPS) calls; do not edit.
#include \"kernels/ops.h\"
namespace kernels {
${decls}
void register_ops(engine::OpRegistry& registry) {
${calls}}
}  // namespace kernels
")

# shader_tiles.h: the tile sizes the shader variants above are compiled with, for their launchers.
function(vmp_tile_function name tiles out)
  set(body "")
  foreach(tile IN LISTS ${tiles})
    string(REPLACE ":" ";" sgs_tm ${tile})
    list(GET sgs_tm 0 sgs)
    list(GET sgs_tm 1 tm)
    string(APPEND body "  if (subgroup_size == ${sgs}) return ${tm};\n")
  endforeach()
  set(${out} "constexpr uint32_t ${name}(uint32_t subgroup_size) {\n${body}  return 0;\n}\n" PARENT_SCOPE)
endfunction()
vmp_tile_function(gemm_tile_rows VMP_GEMM_TILES gemm_fn)
vmp_tile_function(attention_tile_rows VMP_ATTENTION_TILES attention_fn)
list(JOIN VMP_CONV_SHORT_ROWS ", " conv_short_rows)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/kernels/shader_tiles.h CONTENT
"// Generated by kernels/CMakeLists.txt from the tile sizes its shader variants are built with; do not edit.
#pragma once
#include <cstdint>
namespace kernels::tiles {
// Rows of the subgroup GEMM core's tile (TM of gemm.comp and conv2d.comp) at a subgroup size; 0: none built.
${gemm_fn}// Query rows a subgroup of attention_fused.comp owns at a subgroup size; 0: none built.
${attention_fn}// Column groups of 4 * subgroup size head channels the fused attention variants go up to (dg1 .. dgN).
constexpr uint32_t kAttentionColumnGroups = ${VMP_ATTENTION_COLUMN_GROUPS};
// Outputs of a block of the unrolled depthwise variants (ROWS x PIX of depthwise_conv2d.comp).
constexpr uint32_t kDepthwiseBlockRows = ${VMP_DW_ROWS}, kDepthwiseBlockPixels = ${VMP_DW_PIX};
// conv2d's short tiles (rows of output pixels a subgroup owns), smallest first; each is built at the
// subgroup sizes whose GEMM tile is taller.
constexpr uint32_t kConvShortRows[] = {${conv_short_rows}};
}  // namespace kernels::tiles
")

add_library(vmp_kernels STATIC ${VMP_KERNEL_SOURCES} ops.cpp ${registry_cpp})
target_include_directories(vmp_kernels PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
target_link_libraries(vmp_kernels PUBLIC vmp_engine vmp_shaders PRIVATE $<BUILD_INTERFACE:vmp_warnings>)
