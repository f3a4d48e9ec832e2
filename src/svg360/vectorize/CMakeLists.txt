svg360_library(vectorize
  SOURCES gradient_fill.cc trace.cc vectorize.cc view_svg.cc
  DEPS svg360_render ${POTRACE_LIBRARY}
  TESTS trace_test.cc vectorize_test.cc)
target_include_directories(svg360_vectorize PUBLIC ${POTRACE_INCLUDE_DIR})
