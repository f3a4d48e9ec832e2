svg360_library(edit
  SOURCES edit.cc
  DEPS svg360_pipeline
  TESTS edit_test.cc)
if(SVG360_BUILD_TESTS)
  target_link_libraries(svg360_edit_test PRIVATE svg360_pipeline)
endif()
