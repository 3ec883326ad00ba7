// SPDX-License-Identifier: MIT
// The run's header (device, host, build), the --json report, and --compare of two reports.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/entries.h"
#include "bench/torch_peer.h"

namespace bench {

void print_header(const engine::Device& dev, const Options& opt);
// Written to a temporary file and renamed, so a failed or interrupted run leaves no half file.
void write_report(const std::string& path, const engine::Device& dev, const Options& opt, const Ceilings& c,
                  const std::vector<Row>& rows, const TorchPeer& peer, const nlohmann::json& vector_widths = {});
int compare_reports(const std::string& a, const std::string& b);

}  // namespace bench
