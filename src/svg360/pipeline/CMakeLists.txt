svg360_library(pipeline
  SOURCES options.cc pipeline.cc
  DEPS svg360_eval
  TESTS pipeline_test.cc)
