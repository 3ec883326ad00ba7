# SPDX-License-Identifier: MIT
# cmake -DTHREE=three.cjs -DSRC=vmp/view/page -DOUT=viewer_page.html -P assemble_page.cmake
# The viewer page's template: page/viewer.html with three.js, viewer.css and viewer.js inlined, so that
# the page vmp view writes needs nothing but itself. Its @VMP_DATA@ is left for vmp view to fill.
file(READ ${SRC}/viewer.html page)
file(READ ${SRC}/viewer.css css)
file(READ ${SRC}/viewer.js js)
file(READ ${THREE} three)
foreach(part css js three)
  string(TOLOWER "${${part}}" lower)
  string(FIND "${lower}" "</script" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "assemble_page: the ${part} part holds '</script', which would end its inline script early")
  endif()
endforeach()
string(REPLACE "/*@VIEWER_CSS@*/" "${css}" page "${page}")
string(REPLACE "/*@VIEWER_JS@*/" "${js}" page "${page}")
string(REPLACE "/*@THREE_JS@*/" "${three}" page "${page}")
file(WRITE ${OUT}.tmp "${page}")
file(RENAME ${OUT}.tmp ${OUT})
