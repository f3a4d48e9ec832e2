svg360_library(import
  SOURCES align.cc mesh_io.cc views.cc
  DEPS svg360_render tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF spdlog::spdlog
  TESTS import_test.cc)
