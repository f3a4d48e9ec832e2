svg360_library(pipeline
  SOURCES options.cc pipeline.cc
  DEPS svg360_svg
  TESTS pipeline_test.cc)
