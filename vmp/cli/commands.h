// SPDX-License-Identifier: MIT
// The `vmp` subcommands: each adds itself to the app and returns the function that runs it once the
// command line is parsed (exit status; errors are thrown as engine::Error and reported by main).
#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace vmp::cli {

using Command = std::function<int()>;

Command add_capture(CLI::App& app);
Command add_rectify(CLI::App& app);
Command add_sample(CLI::App& app);
Command add_interpolate(CLI::App& app);
Command add_convert(CLI::App& app);
Command add_render(CLI::App& app);
Command add_init_model(CLI::App& app);
Command add_eval(CLI::App& app);
Command add_synth(CLI::App& app);
Command add_view(CLI::App& app);
Command add_dataset(CLI::App& app);
Command add_plot(CLI::App& app);
Command add_convert_tflite(CLI::App& app);
Command add_landmarks(CLI::App& app);
Command add_frames(CLI::App& app);

}  // namespace vmp::cli
