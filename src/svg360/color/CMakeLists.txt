svg360_library(color
  SOURCES color.cc css_color.cc
  DEPS svg360_util PkgConfig::LCMS2
  TESTS color_test.cc)
