svg360_library(lines
  SOURCES solidify.cc trace_lines.cc centre_lines.cc input_strokes.cc
  DEPS svg360_vectorize svg360_segment
  TESTS lines_test.cc)
