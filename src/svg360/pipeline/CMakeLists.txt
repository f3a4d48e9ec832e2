svg360_library(pipeline
  SOURCES options.cc pipeline.cc
  DEPS svg360_render
  TESTS pipeline_test.cc)
