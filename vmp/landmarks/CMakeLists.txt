# SPDX-License-Identifier: MIT
# vmp_tflite: TFLite models converted for the engine (no Vulkan: what the converter fuzzer links).
vmp_library(vmp_tflite SOURCES tflite_convert.cpp PUBLIC vmp_io vmp_base PRIVATE nlohmann_json::nlohmann_json)
# vmp_landmarks: converted models as engine graphs, and BlazePose's landmark model run on them.
vmp_library(vmp_landmarks SOURCES tflite_graph.cpp landmark_model.cpp person_detector.cpp pose_tracker.cpp one_euro.cpp landmark_features.cpp PUBLIC vmp_tflite vmp_engine vmp_kernels)
