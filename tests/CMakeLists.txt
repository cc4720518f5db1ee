# C++ tests: one Catch2 executable from tests/cpp/*.cpp; Python tests: pytest over
# tests/python, run by ctest with the venv's interpreter. Converted image textures are
# cached inside the build tree, never in the user's ~/.cache.
file(GLOB LANCER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp)
add_executable(lancer_tests ${LANCER_TEST_SOURCES})
target_link_libraries(lancer_tests PRIVATE lancer_core Catch2::Catch2 OpenImageIO::OpenImageIO)
target_link_libraries(lancer_tests PRIVATE lancer_volumes)  # test_volumes.cpp: the grid medium
# test_hair.cpp reads strand files and grows grooms directly.
target_sources(lancer_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins/hair/strand_files.cpp
                                    ${CMAKE_SOURCE_DIR}/plugins/hair/groom.cpp)
target_sources(lancer_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins/hair/deep_shadow_map.cpp)  # test_deep_shadows.cpp
target_link_libraries(lancer_tests PRIVATE lancer_radiosity)  # test_radiosity*.cpp: meshing, form factors, solvers
target_link_libraries(lancer_tests PRIVATE lancer_lsystem)  # test_lsystem.cpp: grammar, tDOL, turtle, trees
target_compile_definitions(lancer_tests PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                LANCER_BINARY_DIR="${CMAKE_BINARY_DIR}")
include(Catch)
catch_discover_tests(lancer_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "LANCER_TEST_PLUGIN_DIR=${CMAKE_BINARY_DIR}/tests/plugins;LANCER_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")

# The minimal test plugin proves the plugin interface: it lives outside plugins/ and
# is found through LANCER_PLUGIN_PATH. A twin built with a wrong ABI version proves the check.
lancer_add_plugin(NAME lancer_test_plugin DIR ${CMAKE_BINARY_DIR}/tests/plugins
  TYPES texture:test_gradient SOURCES plugin/test_plugin.cpp)
lancer_add_plugin(NAME lancer_test_plugin_bad_abi DIR ${CMAKE_BINARY_DIR}/tests/plugins_bad_abi
  TYPES texture:test_bad_abi SOURCES plugin/test_plugin.cpp)
target_compile_definitions(lancer_plugin_lancer_test_plugin_bad_abi PRIVATE LANCER_TEST_WRONG_ABI=1)
# Passes and declared effects from a plugin: a pass with progress, cancel and a cache,
# and an integrator that reads its result and declares what it handles.
lancer_add_plugin(NAME lancer_test_passes DIR ${CMAKE_BINARY_DIR}/tests/plugins
  TYPES pass:test_busy integrator:test_pass_colour SOURCES plugin/test_passes.cpp)
# A test-only curve shape (Embree's native curves from inline points): not part of the
# scene contract, found like the test plugin through LANCER_PLUGIN_PATH.
lancer_add_plugin(NAME lancer_test_curves DIR ${CMAKE_BINARY_DIR}/tests/plugins
  TYPES shape:test_curves SOURCES plugin/test_curves.cpp)
# The torture suite's control: an integrator that returns NaN or Inf on purpose, to show
# that the report's non-finite counter counts.
lancer_add_plugin(NAME lancer_test_nonfinite DIR ${CMAKE_BINARY_DIR}/tests/plugins
  TYPES integrator:test_nonfinite SOURCES plugin/test_nonfinite.cpp)

# The strand files of the hair tests and the seeds of the hair fuzz target, written into the
# build tree: no .hair file ships with lancer (the public .hair models are not
# redistributable), so the tests write their own (tests/data/make_hair_files.py).
set(LANCER_HAIR_TEST_DATA ${CMAKE_BINARY_DIR}/test-data/hair)
execute_process(COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/data/make_hair_files.py
                        ${LANCER_HAIR_TEST_DATA} COMMAND_ERROR_IS_FATAL ANY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/make_hair_files.py)

# The fuzz targets: libFuzzer programs with -DLANCER_FUZZ=ON, replays of their regression
# inputs and seeds (ctest fuzz_replay_*) in every other build.
add_subdirectory(fuzz)

# Sanitizer builds have no Python module (cmake/LancerSanitizers.cmake).
if(NOT LANCER_INSTRUMENTED)
  set(LANCER_VENV_PYTHON ${CMAKE_SOURCE_DIR}/.venv/bin/python)
  add_test(NAME pytest COMMAND ${LANCER_VENV_PYTHON} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(pytest PROPERTIES WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    ENVIRONMENT "LANCER_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONPATH=${CMAKE_BINARY_DIR}/python;LANCER_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
endif()
add_dependencies(lancer_tests lancer_make_volume_grids)  # VolumeGrids.CommittedGridsMatchTheGenerator runs it
