# SPDX-License-Identifier: MIT
# The model: graph builders over the engine's builder API (no Vulkan types here).
find_package(ZLIB REQUIRED)
add_library(vmp_model STATIC body_model.cpp bvh.cpp hrnet.cpp motion.cpp npz.cpp render.cpp retarget.cpp
            synthetic_body.cpp transformer.cpp video.cpp model.cpp)
target_link_libraries(vmp_model PUBLIC vmp_engine vmp_kernels PRIVATE ${OpenCV_LIBS} ZLIB::ZLIB nlohmann_json::nlohmann_json vmp_warnings)
target_include_directories(vmp_model SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
