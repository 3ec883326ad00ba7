# SPDX-License-Identifier: MIT
# Host-side 3-D math (vectors, rotation matrices, 6D and axis-angle conversions) on GLM.
vmp_library(vmp_math SOURCES geometry.cpp rotations.cpp spd_solve.cpp PUBLIC glm::glm)
