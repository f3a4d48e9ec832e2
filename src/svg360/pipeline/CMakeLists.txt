add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/viewer/index.html
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_viewer.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/viewer/index.html ${CMAKE_CURRENT_SOURCE_DIR}/embed_viewer.cmake
  COMMENT "Embedding the turntable viewer")
svg360_library(pipeline
  SOURCES options.cc pipeline.cc family_files.cc family_in_memory.cc manifest.cc sprites.cc animation.cc lottie.cc view_canvas.cc viewer.cc ${CMAKE_CURRENT_BINARY_DIR}/viewer_template.cc
  DEPS svg360_segment svg360_import svg360_lines svg360_refine ${GIF_LIBRARY} PkgConfig::WEBP
  TESTS animation_test.cc gradient_views_test.cc lottie_test.cc options_test.cc pipeline_test.cc)
if(SVG360_BUILD_TESTS)
  # The tests score what the pipeline writes with eval's metrics (eval sits above pipeline).
  target_link_libraries(svg360_pipeline_test PRIVATE svg360_eval)
  # The Lottie export is played back by an independent player, Debian's rlottie.
  pkg_check_modules(RLOTTIE REQUIRED IMPORTED_TARGET rlottie)
  target_link_libraries(svg360_pipeline_test PRIVATE PkgConfig::RLOTTIE)
endif()
