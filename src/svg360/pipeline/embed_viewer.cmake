# Turns viewer/index.html into a C++ source holding it as a string (svg360 writes it into every
# output folder, so the binary needs no data files at run time).
file(READ "${INPUT}" CONTENT)
file(WRITE "${OUTPUT}" "// Generated from viewer/index.html by embed_viewer.cmake. Do not edit.\n"
                       "namespace svg360 { extern const char* const kViewerTemplate; "
                       "const char* const kViewerTemplate = R\"SVG360VIEWER(${CONTENT})SVG360VIEWER\"; }\n")
