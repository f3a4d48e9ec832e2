# Fuzz targets. With -DSVG360_FUZZ=ON (clang, `make fuzz`) they are libFuzzer binaries; in the
# normal build each is linked with replay_main.cc and ctest replays the seed corpus and every
# kept crash input (tests/fuzz/regressions/) through it.
foreach(target svg grid ply gltf obj cameras)
  if(SVG360_FUZZ)
    add_executable(svg360_fuzz_${target} ${target}_fuzz.cc)
    target_link_options(svg360_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(svg360_fuzz_${target} PRIVATE svg360_import opencv_imgcodecs)
  elseif(SVG360_BUILD_TESTS)
    add_executable(svg360_replay_${target} ${target}_fuzz.cc replay_main.cc)
    target_link_libraries(svg360_replay_${target} PRIVATE svg360_import opencv_imgcodecs)  # cameras_fuzz writes PNGs
    add_test(NAME fuzz_replay_${target}
             COMMAND svg360_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    set_tests_properties(fuzz_replay_${target} PROPERTIES ENVIRONMENT "SVG360_MODULE_DIR=${PROJECT_BINARY_DIR}/modules"
                         LABELS fast TIMEOUT 300)
  endif()
endforeach()
