# The flags of `svg360 run`, shared by the program and the Python module (python/).
add_library(svg360_run_flags STATIC run_flags.cc)
target_link_libraries(svg360_run_flags PUBLIC svg360_pipeline CLI11::CLI11)

add_executable(svg360 main.cc commands.cc bench3d_command.cc bench.cc edit_command.cc compare_command.cc eval_command.cc ablation_command.cc bench_splat_command.cc fidelity_command.cc batch_command.cc sprites_command.cc serve_command.cc corpus_command.cc)
target_link_libraries(svg360 PRIVATE svg360_run_flags svg360_pipeline svg360_eval svg360_edit svg360_batch svg360_serve CLI11::CLI11)
target_compile_definitions(svg360 PRIVATE SVG360_VERSION="${PROJECT_VERSION}")
set_target_properties(svg360 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(SVG360_BUILD_TESTS)
  # The command line as a user meets it: exit codes, messages, nothing written on bad input.
  add_test(NAME cli_contract
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli_test.sh $<TARGET_FILE:svg360>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # svg360 batch over the dev and stress sets: failures isolated, kill -9 and --resume, shards,
  # GNU parallel, batch-report (about a minute).
  add_test(NAME batch_catalogue
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/batch_test.sh $<TARGET_FILE:svg360> ${PROJECT_SOURCE_DIR}/../shared/data
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # deploy/k8s/svg360-job.yaml: parsed offline by kubectl, and its container arguments run once
  # per JOB_COMPLETION_INDEX as the pods would.
  add_test(NAME k8s_indexed_job
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/k8s_test.sh $<TARGET_FILE:svg360> ${PROJECT_SOURCE_DIR}/../shared/data
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # The turntable viewer in headless Chromium (make test installs chromium and playwright-core
  # into build/browser first).
  add_test(NAME browser_viewer
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/run.sh $<TARGET_FILE:svg360> ${PROJECT_BINARY_DIR}/browser)
  # The construct suite (issue 40): view 0 of every tests/constructs drawing against the drawing;
  # those listed in known-failures.tsv must fail, the rest pass (about a minute).
  add_test(NAME fidelity_constructs
           COMMAND $<TARGET_FILE:svg360> fidelity tests/constructs --known-failures tests/constructs/known-failures.tsv
                   --check --report ${PROJECT_BINARY_DIR}/fidelity-constructs.md
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(fidelity_constructs PROPERTIES LABELS slow TIMEOUT 1200
                       ENVIRONMENT "SVG360_MODULE_DIR=${PROJECT_BINARY_DIR}/modules")
  # --export-lottie played by lottie-web (npm) in headless Chromium, canvas and SVG renderers.
  add_test(NAME browser_lottie
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/lottie_run.sh $<TARGET_FILE:svg360> ${PROJECT_BINARY_DIR}/browser)
  # --export-gif / --export-webp read back by Pillow (Debian's python3-pil).
  add_test(NAME animation_exports
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/animation_test.sh $<TARGET_FILE:svg360>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(animation_exports PROPERTIES LABELS fast TIMEOUT 300
                       ENVIRONMENT "SVG360_MODULE_DIR=${PROJECT_BINARY_DIR}/modules")
  # Inkscape renders our views as librsvg does, and runs our extension headless (make
  # test-editors installs Inkscape first; make test leaves them out).
  add_test(NAME inkscape_rendering
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/inkscape_test.sh $<TARGET_FILE:svg360>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME inkscape_extension
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/inkscape_extension_test.sh $<TARGET_FILE:svg360>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_contract batch_catalogue k8s_indexed_job PROPERTIES LABELS slow TIMEOUT 1800)
  # The shell tests that read ../shared/data exit 77 when it is missing: ctest reports them skipped.
  set_tests_properties(batch_catalogue k8s_indexed_job PROPERTIES SKIP_RETURN_CODE 77)
  # svg360 serve's page in headless Chromium: upload, turn, thickness, recolour, zip, undo.
  add_test(NAME browser_serve
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/browser/serve_run.sh $<TARGET_FILE:svg360> ${PROJECT_BINARY_DIR}/browser
                   ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(browser_viewer browser_lottie browser_serve PROPERTIES LABELS browser TIMEOUT 900)
  # svg360 serve over HTTP: refusals, traversal, tokens, 50 uploads with J = 2, kill -9 and a
  # restart, 1,000 GETs (figures in build/serve-figures.json).
  add_test(NAME serve_http
           COMMAND /usr/bin/python3 -m pytest -q -s -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/serve
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(serve_http PROPERTIES LABELS slow TIMEOUT 900
                       ENVIRONMENT "SVG360=$<TARGET_FILE:svg360>;SVG360_DATA=${PROJECT_SOURCE_DIR}/../shared/data;SVG360_SERVE_REPORT=${PROJECT_BINARY_DIR}/serve-figures.json")
  set_tests_properties(inkscape_rendering inkscape_extension PROPERTIES LABELS editors TIMEOUT 1200)
endif()
