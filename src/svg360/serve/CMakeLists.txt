# `svg360 serve` (issue 38): the page (page/index.html, page/app.js) is embedded in the binary.
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cc
  COMMAND ${CMAKE_COMMAND} -DHTML=${CMAKE_CURRENT_SOURCE_DIR}/page/index.html -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/page/app.js
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/page_assets.cc -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/app.js ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  COMMENT "Embedding the serve page")
find_package(PkgConfig REQUIRED)
find_package(OpenSSL REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
svg360_library(serve
  SOURCES store.cc jobs.cc security.cc downloads.cc serve.cc ${CMAKE_CURRENT_BINARY_DIR}/page_assets.cc
  DEPS svg360_batch svg360_svg svg360_color PkgConfig::HTTPLIB PkgConfig::LIBZIP OpenSSL::Crypto
  TESTS serve_test.cc)
