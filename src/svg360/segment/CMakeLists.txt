svg360_library(segment
  SOURCES schedule.cc regions.cc memory_read.cc hull.cc segment.cc
  DEPS svg360_camera svg360_color
  TESTS segment_test.cc)
if(SVG360_BUILD_TESTS)
  # The tests render lifted drawings to propagate over (render sits below segment only for them).
  target_link_libraries(svg360_segment_test PRIVATE svg360_render)
endif()
