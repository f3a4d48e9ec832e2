# The Python module (`import svg360`): the native part _svg360 (pybind11) beside the package's
# Python files, in <build>/python/svg360/ with a copy of the OpenCV module in modules/, so
# `PYTHONPATH=<build>/python python3 -c "import svg360"` works from the build tree. Built for
# Debian's /usr/bin/python3 unless -DPython3_EXECUTABLE= names another; skipped (with a
# message) where pybind11 or Python's headers are missing.
# Not in the sanitized and fuzzing builds: a sanitized extension cannot be loaded into an
# unsanitized Python without preloading the runtime, and its stages are tested there already.
if(SVG360_SANITIZE OR SVG360_FUZZ)
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "svg360: pybind11 or Python 3's headers not found; the Python module is not built")
  return()
endif()

set(SVG360_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/svg360)
# NO_EXTRAS: no link-time optimization or stripping (the stages are built without LTO).
pybind11_add_module(svg360_python NO_EXTRAS module.cc)
target_link_libraries(svg360_python PRIVATE svg360_run_flags svg360_pipeline)
target_compile_definitions(svg360_python PRIVATE SVG360_VERSION="${PROJECT_VERSION}")
# The stages stay private to the module, as in libsvg360.
target_link_options(svg360_python PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(svg360_python PROPERTIES OUTPUT_NAME _svg360 LIBRARY_OUTPUT_DIRECTORY ${SVG360_PYTHON_PACKAGE})
# The package's Python files follow their sources on every build; the OpenCV module is copied
# beside the native part whenever that is linked.
add_custom_command(OUTPUT ${SVG360_PYTHON_PACKAGE}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/python/svg360/__init__.py ${SVG360_PYTHON_PACKAGE}/__init__.py
  DEPENDS ${PROJECT_SOURCE_DIR}/python/svg360/__init__.py)
add_custom_target(svg360_python_files ALL DEPENDS ${SVG360_PYTHON_PACKAGE}/__init__.py)
add_dependencies(svg360_python svg360_python_files)
add_custom_command(TARGET svg360_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SVG360_PYTHON_PACKAGE}/modules
  COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:svg360_opencv_extra> ${SVG360_PYTHON_PACKAGE}/modules/)

# Installed where Debian's Python looks (PREFIX/lib/python3/dist-packages: /usr for the .deb;
# scripts/install.sh points the user's Python at a ~/.local prefix with a .pth file).
set(SVG360_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "where the svg360 Python package is installed, under the prefix")
install(TARGETS svg360_python LIBRARY DESTINATION ${SVG360_PYTHON_INSTALL_DIR}/svg360)
install(FILES ${PROJECT_SOURCE_DIR}/python/svg360/__init__.py DESTINATION ${SVG360_PYTHON_INSTALL_DIR}/svg360)
install(TARGETS svg360_opencv_extra LIBRARY DESTINATION ${SVG360_PYTHON_INSTALL_DIR}/svg360/modules)

if(SVG360_BUILD_TESTS)
  # pytest (Debian's python3-pytest) over python/tests against the build tree's package.
  add_test(NAME python_module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_module PROPERTIES LABELS fast TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SVG360_BIN=$<TARGET_FILE:svg360>")
endif()
