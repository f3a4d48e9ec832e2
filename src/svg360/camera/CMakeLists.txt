svg360_library(camera
  SOURCES camera.cc grid.cc
  DEPS svg360_util Eigen3::Eigen
  TESTS camera_test.cc)
