# OpenCV core and imgproc only: imgcodecs and ximgproc are reached through the module below
# (opencv_extra.h), so a command that needs neither never loads their ~110 libraries.
svg360_library(util
  SOURCES error.cc heap.cc image.cc opencv_extra.cc output_dir.cc progress.cc text.cc
  DEPS opencv_core opencv_imgproc ${CMAKE_DL_LIBS} PNG::PNG spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb
  TESTS enum_names_test.cc heap_test.cc image_test.cc output_dir_test.cc)
target_include_directories(svg360_util PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(svg360_util PRIVATE SVG360_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")

# libsvg360_opencv_extra.so: imgcodecs and ximgproc behind one table of functions, dlopen()ed on
# first use. In the build tree it lies in modules/ beside the program; installed, in
# <libdir>/svg360.
add_library(svg360_opencv_extra MODULE opencv_extra_module.cc)
target_include_directories(svg360_opencv_extra PRIVATE ${PROJECT_SOURCE_DIR}/src ${OpenCV_INCLUDE_DIRS})
target_link_libraries(svg360_opencv_extra PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_ximgproc)
set_target_properties(svg360_opencv_extra PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/modules)
install(TARGETS svg360_opencv_extra LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/svg360)
# Whatever links the stages finds the module built.
add_dependencies(svg360_util svg360_opencv_extra)
if(SVG360_BUILD_TESTS)
  target_link_libraries(svg360_util_test PRIVATE opencv_imgcodecs)  # encodes and decodes PNGs to check ours
endif()

# Helpers shared by every stage's tests (paths to test data, small image checks).
add_library(svg360_testing STATIC testing.cc)
target_include_directories(svg360_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(svg360_testing PUBLIC svg360_util)
