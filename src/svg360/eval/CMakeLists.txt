svg360_library(eval
  SOURCES roundtrip.cc
  DEPS svg360_refine)
