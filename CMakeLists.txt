cmake_minimum_required(VERSION 3.20)
project(lancer VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Everything lands in build/{bin,lib,plugins,python}; the core finds its plugins
# relative to its own shared library, so the build tree runs as it is.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(LANCER_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib/lancer/plugins)
set(CMAKE_BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")

# A wheel (pip install ., pyproject.toml) builds the package only: no tests, no benchmarks.
option(LANCER_TESTS "build the tests and benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(LancerDependencies)
include(LancerPlugin)
include(LancerSanitizers)

enable_testing()

add_subdirectory(core)
add_subdirectory(plugins)
if(NOT LANCER_INSTRUMENTED)  # see cmake/LancerSanitizers.cmake
  add_subdirectory(python)
endif()
if(LANCER_TESTS)
  add_subdirectory(tests)
  if(NOT LANCER_INSTRUMENTED)
    add_subdirectory(benchmarks)
  endif()
endif()
if(NOT LANCER_INSTRUMENTED)
  include(LancerInstall)
endif()
