cmake_minimum_required(VERSION 3.25)
project(svg360 VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every stage library is linked into libsvg360.so as well as into the program.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SVG360_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SVG360_FUZZ "Build libFuzzer targets (clang)" OFF)
option(SVG360_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# -Wno-restrict: GCC 12 reports false positives in std::string concatenation (GCC bug 105329).
add_compile_options(-Wall -Wextra -Wno-restrict)
# No fused multiply-adds: a build for a newer CPU (-march=native, or a loop compiled for one with
# target_clones) then rounds exactly as the x86-64 baseline does, so the outputs' bytes do not
# depend on the instruction set.
add_compile_options(-ffp-contract=off)

if(SVG360_SANITIZE OR SVG360_FUZZ)
  # ASan + UBSan (leaks included) for everything; UBSan findings abort so tests fail on them.
  # -O1 and line tables only (-g1), as the ASan documentation advises: reports still name file
  # and line, and a sanitized build compiles about 3x faster than at -O2 -g (segment.cc: 43 s
  # against 142 s on the 2-core CI machine).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SVG360_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0 cairo)
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)
find_package(pugixml REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
find_package(PNG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_library(POTRACE_LIBRARY potrace REQUIRED)
# Animated turntables (pipeline/animation.h): giflib and libwebp's animation encoder.
find_library(GIF_LIBRARY gif REQUIRED)
find_path(GIF_INCLUDE_DIR gif_lib.h REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebpmux libwebp)
find_path(POTRACE_INCLUDE_DIR potracelib.h REQUIRED)

if(SVG360_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# svg360_library(NAME SOURCES... DEPS ...) adds one stage library and, when tests are on,
# one test executable from the NAME_*_test.cc files listed in TESTS.
function(svg360_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;TESTS" ${ARGN})
  add_library(svg360_${name} STATIC ${ARG_SOURCES})
  target_include_directories(svg360_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(svg360_${name} PUBLIC ${ARG_DEPS})
  if(SVG360_BUILD_TESTS AND ARG_TESTS)
    add_executable(svg360_${name}_test ${ARG_TESTS})
    target_link_libraries(svg360_${name}_test PRIVATE svg360_${name} svg360_testing GTest::gtest_main)
    # Once ctest has read the discovered list, cmake/test_labels.cmake labels each case fast or
    # slow and sets its time limit.
    gtest_discover_tests(svg360_${name}_test
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      TEST_LIST svg360_${name}_TESTS
      PROPERTIES ENVIRONMENT "SVG360_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
                 ENVIRONMENT_MODIFICATION "SVG360_MODULE_DIR=set:${PROJECT_BINARY_DIR}/modules"
      DISCOVERY_TIMEOUT 60)
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/svg360_${name}_labels.cmake
         "include(${PROJECT_SOURCE_DIR}/cmake/test_labels.cmake)\nsvg360_label_tests(\"\${svg360_${name}_TESTS}\")\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/svg360_${name}_labels.cmake)
  endif()
endfunction()

add_subdirectory(src/svg360)
add_subdirectory(tests/fuzz)

# Installing: the program, libsvg360 with its public header, a CMake package
# (find_package(svg360) -> svg360::svg360), a pkg-config file, the Inkscape extension; and a .deb
# (cpack -G DEB, dependencies from dpkg-shlibdeps).
include(CMakePackageConfigHelpers)
install(TARGETS svg360 RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS svg360_shared EXPORT svg360Targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/svg360)
install(EXPORT svg360Targets NAMESPACE svg360:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/svg360)
configure_package_config_file(cmake/svg360Config.cmake.in ${PROJECT_BINARY_DIR}/svg360Config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/svg360)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/svg360ConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/svg360Config.cmake ${PROJECT_BINARY_DIR}/svg360ConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/svg360)
# The .pc finds its prefix from where it lies, so `cmake --install --prefix DIR` needs no reconfigure.
file(RELATIVE_PATH SVG360_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/svg360.pc.in ${PROJECT_BINARY_DIR}/svg360.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/svg360.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES extensions/inkscape/svg360_turntable.inx DESTINATION ${CMAKE_INSTALL_DATADIR}/svg360/inkscape)
install(PROGRAMS extensions/inkscape/svg360_turntable.py DESTINATION ${CMAKE_INSTALL_DATADIR}/svg360/inkscape)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME svg360)
set(CPACK_PACKAGE_CONTACT "svg360 maintainers <svg360@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "one SVG in, a consistent family of editable multiview SVGs out")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
# The Python module (/usr/lib/python3/dist-packages/svg360) needs Debian's Python and numpy.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
