svg360_library(svg
  SOURCES document.cc style.cc renderer.cc drawing.cc gradient.cc path_data.cc shape_outline.cc transform.cc
  DEPS svg360_color pugixml::pugixml PkgConfig::RSVG
  TESTS document_test.cc drawing_test.cc path_data_test.cc gradient_test.cc shape_outline_test.cc)
