# SPDX-License-Identifier: MIT
# File formats: .npz/.npy archives, AMASS motions in them, BVH, ASF/AMC, person-box files, JSON files and atomic
# writes.
# No Vulkan and no OpenCV: the parser fuzzers link exactly this.
vmp_library(vmp_io SOURCES amass_npz.cpp asf_amc.cpp atomic_file.cpp box_file.cpp bvh.cpp json_file.cpp npz.cpp sha256.cpp tflite.cpp
            PUBLIC vmp_base vmp_math nlohmann_json::nlohmann_json PRIVATE ZLIB::ZLIB)
