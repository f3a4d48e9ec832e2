# Turns page/index.html and page/app.js into a C++ source holding them as strings.
file(READ "${HTML}" HTML_CONTENT)
file(READ "${SCRIPT}" SCRIPT_CONTENT)
file(WRITE "${OUTPUT}" "// Generated from src/svg360/serve/page by embed_page.cmake. Do not edit.\n"
  "namespace svg360::serve {\n"
  "extern const char* const kPageHtml; const char* const kPageHtml = R\"SVG360PAGE(${HTML_CONTENT})SVG360PAGE\";\n"
  "extern const char* const kPageScript; const char* const kPageScript = R\"SVG360PAGE(${SCRIPT_CONTENT})SVG360PAGE\";\n"
  "}\n")
