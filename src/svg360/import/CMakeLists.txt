svg360_library(import
  SOURCES align.cc gaussian_ply_reader.cc mesh_io.cc views.cc
  DEPS svg360_render tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF spdlog::spdlog
  TESTS import_test.cc)
if(SVG360_BUILD_TESTS)
  target_link_libraries(svg360_import_test PRIVATE opencv_imgcodecs)  # writes view folders' PNGs
endif()
