svg360_library(refine
  SOURCES refine.cc svg_writer.cc
  DEPS svg360_vectorize
  TESTS refine_test.cc)
