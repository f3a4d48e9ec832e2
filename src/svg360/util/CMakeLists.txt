svg360_library(util
  SOURCES error.cc image.cc output_dir.cc progress.cc text.cc
  DEPS ${OpenCV_LIBS} PNG::PNG spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb
  TESTS image_test.cc output_dir_test.cc)
target_include_directories(svg360_util PUBLIC ${OpenCV_INCLUDE_DIRS})

# Helpers shared by every stage's tests (paths to test data, small image checks).
add_library(svg360_testing STATIC testing.cc)
target_include_directories(svg360_testing PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(svg360_testing PUBLIC svg360_util)
