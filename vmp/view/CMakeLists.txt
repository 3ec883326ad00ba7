# SPDX-License-Identifier: MIT
# The viewer page (vmp view): one self-contained HTML file that plays motions on the body in a
# browser, offline. The page's template (page/ with three.js from npm inlined) is assembled at build
# time and compiled into the library; three.js comes from `npm ci --prefix vmp/view` (pinned by
# package-lock.json; .ci/install-deps runs it). Without it the library still builds and vmp view
# says how to get it.
set(three ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three/build/three.cjs)
set(page ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.html)
vmp_library(vmp_view SOURCES view_page.cpp page_template.cpp PUBLIC vmp_motion PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(vmp_view PRIVATE ${VMP_VERSION_INCLUDE_DIR})
if(EXISTS ${three})
  set(parts ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.html ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.css
            ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.js)
  add_custom_command(OUTPUT ${page}
                     COMMAND ${CMAKE_COMMAND} -DTHREE=${three} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/page -DOUT=${page}
                             -P ${CMAKE_CURRENT_SOURCE_DIR}/assemble_page.cmake
                     DEPENDS ${three} ${parts} ${CMAKE_CURRENT_SOURCE_DIR}/assemble_page.cmake
                     COMMENT "Assembling the viewer page (three.js inlined)" VERBATIM)
  # page_template.cpp includes the page with .incbin, which the compiler cannot see as a dependency.
  set_source_files_properties(page_template.cpp PROPERTIES OBJECT_DEPENDS ${page}
                              COMPILE_DEFINITIONS "VMP_VIEWER_PAGE=\"${page}\"")
else()
  message(WARNING "three.js is not installed (${three} is missing): `vmp view` and `--html` will fail with how to "
                  "get it. Run `npm ci --prefix vmp/view` (.ci/install-deps does) and configure again.")
endif()
# Line charts as PNG files (vmp plot: a training run's losses), drawn with OpenCV.
vmp_library(vmp_plot SOURCES line_plot.cpp PUBLIC vmp_base PRIVATE vmp_capture ${OpenCV_LIBS})
