// SPDX-License-Identifier: MIT
// The viewer page's template as the build assembled it (vmp/view/CMakeLists.txt): page/viewer.html
// with three.js, viewer.css and viewer.js inlined, its @VMP_DATA@ still to fill.
#pragma once
#include <string_view>

namespace vmp {

// Empty when this build found no three.js (npm ci was not run in vmp/view).
std::string_view viewer_page_template();

}  // namespace vmp
