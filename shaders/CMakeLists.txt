# SPDX-License-Identifier: MIT
# Every shader variant the project ships; see cmake/shaders.cmake.
vmp_shader(NAME scaled_add SOURCE scaled_add.comp)
vmp_shader(NAME copy SOURCE copy.comp)
vmp_shader(NAME fma_peak SOURCE fma_peak.comp)

vmp_shader_library(vmp_shaders)
