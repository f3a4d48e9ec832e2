# libsvg360.so: the public interface (src/svg360/svg360.h) over the stage libraries, which are
# linked in privately: their symbols stay hidden (--exclude-libs), and a consumer needs only the
# header and the library, not OpenCV or TBB headers.
add_library(svg360_shared SHARED svg360.cc)
target_link_libraries(svg360_shared PRIVATE svg360_pipeline)
target_link_options(svg360_shared PRIVATE -Wl,--exclude-libs,ALL)
target_compile_definitions(svg360_shared PRIVATE SVG360_VERSION="${PROJECT_VERSION}")
target_include_directories(svg360_shared INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(svg360_shared PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  OUTPUT_NAME svg360
  EXPORT_NAME svg360
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  PUBLIC_HEADER ${PROJECT_SOURCE_DIR}/src/svg360/svg360.h
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(SVG360_BUILD_TESTS)
  # cmake --install into a temporary prefix, examples/consumer built against it (find_package and
  # pkg-config) and run, exported symbols, cpack -G DEB.
  add_test(NAME install_library
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/install_test.sh ${PROJECT_BINARY_DIR}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_library PROPERTIES LABELS slow TIMEOUT 1800)
endif()
