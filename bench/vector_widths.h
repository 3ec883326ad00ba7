// SPDX-License-Identifier: MIT
// --vector-widths: the same entries at lavapipe's other vector width (256 <-> 512 bits), timed in a
// child process in the same run (lavapipe reads LP_NATIVE_VECTOR_WIDTH once per process), printed
// side by side with this run's: the measurement behind engine/driver_knobs.h's choice.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/entries.h"

namespace bench {

// child_args: this run's mode and options for the child (no --json, --torch or --vector-widths).
// Returns what was measured for the JSON report ({"ran": false, "why_not": ...} when it was not).
nlohmann::json compare_vector_widths(const engine::Device& dev, const Ceilings& c, const std::vector<Row>& rows,
                                     const std::vector<std::string>& child_args);

}  // namespace bench
