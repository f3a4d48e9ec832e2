svg360_library(refine
  SOURCES refine.cc
  DEPS svg360_vectorize
  TESTS refine_test.cc)
if(SVG360_BUILD_TESTS)
  target_link_libraries(svg360_refine_test PRIVATE svg360_eval)
endif()
if(SVG360_BUILD_TESTS)
  # The round trip (eval) scores the refined views against their renders.
  target_link_libraries(svg360_refine_test PRIVATE svg360_eval)
endif()
