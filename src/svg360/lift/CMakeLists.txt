svg360_library(lift
  SOURCES asset.cc inflate/inflate.cc inflate/thickness.cc inflate/object_mesher.cc inflate/parts_model.cc inflate/limbs.cc inflate/object_model.cc inflate/layers.cc inflate/seal.cc inflate/shape.cc inflate/depth_prior.cc export.cc gaussian_ply.cc
  DEPS svg360_svg svg360_camera TinyGLTF::TinyGLTF
  TESTS inflate/inflate_test.cc inflate/shape_test.cc inflate/depth_prior_test.cc)
