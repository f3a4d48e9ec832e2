svg360_library(segment
  SOURCES schedule.cc regions.cc memory_read.cc hull.cc segment.cc
  DEPS svg360_render
  TESTS segment_test.cc)
