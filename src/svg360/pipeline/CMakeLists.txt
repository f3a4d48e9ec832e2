svg360_library(pipeline
  SOURCES options.cc pipeline.cc
  DEPS svg360_refine
  TESTS pipeline_test.cc)
