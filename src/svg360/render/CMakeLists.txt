svg360_library(render
  SOURCES rasterizer.cc raster_tiles.cc surface_reader.cc resolve.cc splat.cc contact_sheet.cc
  DEPS svg360_lift
  TESTS rasterizer_test.cc shape_render_test.cc splat_test.cc)
if(SVG360_BUILD_TESTS)
  # The splat tests read TRELLIS-style PLYs through import's reader (import sits above render).
  target_link_libraries(svg360_render_test PRIVATE svg360_import)
endif()
