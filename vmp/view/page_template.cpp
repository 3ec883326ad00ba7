// SPDX-License-Identifier: MIT
#include "vmp/view/page_template.h"

#ifdef VMP_VIEWER_PAGE
// The assembled page (about 1.4 MB) as read-only bytes of the library, named by two symbols.
asm(".pushsection .rodata\n"
    ".balign 16\n"
    ".global vmp_viewer_page_begin\n"
    "vmp_viewer_page_begin:\n"
    ".incbin \"" VMP_VIEWER_PAGE "\"\n"
    ".global vmp_viewer_page_end\n"
    "vmp_viewer_page_end:\n"
    ".byte 0\n"
    ".popsection\n");
extern "C" const char vmp_viewer_page_begin[];
extern "C" const char vmp_viewer_page_end[];
#endif

namespace vmp {

std::string_view viewer_page_template() {
#ifdef VMP_VIEWER_PAGE
  return {vmp_viewer_page_begin, size_t(vmp_viewer_page_end - vmp_viewer_page_begin)};
#else
  return {};
#endif
}

}  // namespace vmp
