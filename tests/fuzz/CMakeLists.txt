# Fuzz targets (docs/hardening.md). Adding one is adding one file, fuzz_NAME.cpp, that
# defines LLVMFuzzerTestOneInput and declares in lines of its own:
#
#   // fuzz-seeds: scenes/*.json tests/broken_scenes/*.json   globs from the source root
#                  (or from the build tree with @build/: files the build writes)
#   // fuzz-sources: plugins/patches/patch_file.cpp           optional: plugin code it calls
#   // fuzz-options: -max_len=65536                           optional: libFuzzer flags
#   // fuzz-link: none                                         optional: do not link the core
#                                                              (fuzz-sources are all it needs)
#   // fuzz-libraries: lancer_volumes                          optional: CMake targets it links
#
# A reader that stands alone (fuzz-link: none) is built from its own sources only: its
# fuzz program is ready as soon as they compile, without waiting for the whole core.
#
# Regression inputs (what a fuzz run found, once fixed) go to regressions/NAME/.
#
# With -DLANCER_FUZZ=ON each target is a libFuzzer program, and build-fuzz/fuzz/NAME/
# holds its seeds (copied, one folder) and its options for tests/fuzz/run_fuzzers.sh. In
# every build, ctest's fuzz_replay_NAME runs the target once on each regression input and
# each seed: with libFuzzer's main (-runs=0) or, without it, with replay_main.cpp.
file(GLOB LANCER_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)

# All the fuzz targets and every plugin they may load, and nothing else: what `make fuzz`
# builds (the Catch2 tests are not needed there).
get_property(plugins GLOBAL PROPERTY LANCER_PLUGIN_TARGETS)
add_custom_target(lancer_fuzz_targets)
add_dependencies(lancer_fuzz_targets ${plugins})
if(NOT LANCER_FUZZ)
  add_library(lancer_fuzz_replay OBJECT replay_main.cpp)
endif()

foreach(source ${LANCER_FUZZ_TARGETS})
  get_filename_component(target ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  set(seeds "")
  set(sources "")
  set(options "")
  set(link "")
  # The header lines are read here, at configure time: an edit of them must reconfigure.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
  set(libraries "")
  file(STRINGS ${source} header REGEX "^// fuzz-(seeds|sources|options|link|libraries):")
  foreach(line ${header})
    string(REGEX MATCH "^// fuzz-([a-z]+): *(.*)$" _ "${line}")
    separate_arguments(values UNIX_COMMAND "${CMAKE_MATCH_2}")
    list(APPEND ${CMAKE_MATCH_1} ${values})
  endforeach()

  list(TRANSFORM sources PREPEND ${CMAKE_SOURCE_DIR}/)
  if(LANCER_FUZZ)
    add_executable(${target} ${source} ${sources})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${source} ${sources} $<TARGET_OBJECTS:lancer_fuzz_replay>)
  endif()
  if(link STREQUAL "none")
    target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
  else()
    target_link_libraries(${target} PRIVATE lancer_core)
  endif()
  if(libraries)
    target_link_libraries(${target} PRIVATE ${libraries})
  endif()
  add_dependencies(lancer_fuzz_targets ${target})
  target_compile_definitions(${target} PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

  # The seeds in one folder, each named by its path ("scenes/data/vase.obj" ->
  # "scenes_data_vase.obj"), since libFuzzer reads a corpus as folders.
  set(seed_dir ${CMAKE_BINARY_DIR}/fuzz/${name}/seeds)
  file(REMOVE_RECURSE ${seed_dir})
  file(MAKE_DIRECTORY ${seed_dir})
  list(TRANSFORM seeds REPLACE "^@build/" "${CMAKE_BINARY_DIR}/")
  list(TRANSFORM seeds PREPEND ${CMAKE_SOURCE_DIR}/ REGEX "^[^/]")
  file(GLOB seed_files CONFIGURE_DEPENDS ${seeds})
  if(NOT seed_files)
    message(FATAL_ERROR "${source}: its fuzz-seeds match no file")
  endif()
  foreach(seed ${seed_files})
    string(FIND ${seed} ${CMAKE_BINARY_DIR}/ in_build)
    if(in_build EQUAL 0)
      file(RELATIVE_PATH relative ${CMAKE_BINARY_DIR} ${seed})
    else()
      file(RELATIVE_PATH relative ${CMAKE_SOURCE_DIR} ${seed})
    endif()
    string(REPLACE "/" "_" flat ${relative})
    configure_file(${seed} ${seed_dir}/${flat} COPYONLY)
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz/${name}/options "${options}\n")

  set(replay ${seed_dir})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  if(IS_DIRECTORY ${regressions})
    list(PREPEND replay ${regressions})
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND ${target} -runs=0 ${replay})
endforeach()
