# Labels and time limits of the GoogleTest cases, read by ctest after each test binary's discovered
# list (svg360_library in CMakeLists.txt includes it). Every case is `fast` (300 s limit) unless it
# is listed here as `slow` (1,800 s): the sweeps over a whole shared data set and the longest
# whole-family checks, which `make test` runs and `make test-asan-ci` leaves out (`ctest -LE slow`).
set(SVG360_SLOW_TESTS
  Render.FrontViewReproducesTheInputOnTheDevSet
  Drawing.EveryStressSvgLoadsAndPartAreasSumToForeground
  Pipeline.ViewZeroIsTheInputOnItsOwnCanvas
  Render.ViewsFiveDegreesApartAgree
  Pipeline.LineIconsBecomeFamiliesOfStrokedViews
  Family.SpatialPropagationRecoversThePartIds
  Refine.RoundTripMatchesTheRenderedViews
  Lottie.EveryFrameOfTheDevAndLineFamiliesMatchesItsView)

# Labels each of `tests` (a binary's discovered test names) fast or slow, with its time limit.
function(svg360_label_tests tests)
  foreach(test IN LISTS tests)
    list(FIND SVG360_SLOW_TESTS "${test}" slow)
    if(NOT slow EQUAL -1)
      set_tests_properties(${test} PROPERTIES LABELS slow TIMEOUT 1800)
    else()
      set_tests_properties(${test} PROPERTIES LABELS fast TIMEOUT 300)
    endif()
  endforeach()
endfunction()
