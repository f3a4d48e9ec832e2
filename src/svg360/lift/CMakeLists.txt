svg360_library(lift
  SOURCES asset.cc inflate/inflate.cc inflate/layers.cc inflate/shape.cc export.cc
  DEPS svg360_svg svg360_camera
  TESTS inflate/inflate_test.cc inflate/shape_test.cc)
