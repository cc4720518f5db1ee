# The engine library. Each concept is a folder; every .cpp under core/ except the
# command line belongs to it.
file(GLOB_RECURSE LANCER_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER LANCER_CORE_SOURCES EXCLUDE REGEX "/cli/")

add_library(lancer_core SHARED ${LANCER_CORE_SOURCES})
target_include_directories(lancer_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(lancer_core PUBLIC LANCER_VERSION="${PROJECT_VERSION}")
target_link_libraries(lancer_core
  PUBLIC embree TBB::tbb nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE OpenImageIO::OpenImageIO PkgConfig::OCIO ${CMAKE_DL_LIBS})
set_target_properties(lancer_core PROPERTIES OUTPUT_NAME lancer_core)

# The shipped OCIO config sits beside the library, where paths.cpp looks for it.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/color/config.ocio
               ${CMAKE_BINARY_DIR}/lib/lancer/ocio/config.ocio COPYONLY)

add_executable(lancer cli/main.cpp cli/progress.cpp cli/python_forward.cpp)
target_link_libraries(lancer PRIVATE lancer_core CLI11::CLI11)
# `lancer batch` runs lancer.batch with this interpreter unless LANCER_PYTHON is set at run
# time or a python3 sits beside the executable (core/cli/python_forward.h).
set(LANCER_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "the Python that lancer batch runs")
target_compile_definitions(lancer PRIVATE LANCER_CONFIGURED_PYTHON="${LANCER_PYTHON}")
