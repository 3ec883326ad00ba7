# SPDX-License-Identifier: MIT
# vmp_model_config: the model configs and their JSON (no Vulkan; what the config fuzzer links).
vmp_library(vmp_model_config SOURCES config.cpp PUBLIC vmp_base PRIVATE nlohmann_json::nlohmann_json)
# vmp_model: the networks as engine graphs (transformer, HRNet, motion VAE, video encoder), weights
# and model folders, and what the prior does with whole motions (rectify, sample, interpolate, eval).
vmp_library(vmp_model
            SOURCES hrnet.cpp latent_basis.cpp model.cpp model_folder.cpp motion_fit.cpp motion_vae.cpp prior_eval.cpp prior_heldout.cpp prior_tools.cpp random_weights.cpp
                    transformer.cpp video_encoder.cpp
            PUBLIC vmp_engine vmp_kernels vmp_motion vmp_model_config)
target_include_directories(vmp_model PUBLIC $<BUILD_INTERFACE:${VMP_VERSION_INCLUDE_DIR}>)
set_source_files_properties(model_folder.cpp PROPERTIES COMPILE_DEFINITIONS VMP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/vmp/data")
