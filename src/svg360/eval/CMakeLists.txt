svg360_library(eval
  SOURCES roundtrip.cc metrics.cc
  DEPS svg360_refine
  TESTS metrics_test.cc)
