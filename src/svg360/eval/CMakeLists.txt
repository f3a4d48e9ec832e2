svg360_library(eval
  SOURCES roundtrip.cc metrics.cc novel_views.cc
  DEPS svg360_pipeline
  TESTS metrics_test.cc novel_views_test.cc)
