# OpenVDB's headers are heavy: they stay inside this plugin (and the tests and fuzz target
# that link lancer_volumes). Debian's FindOpenVDB.cmake lives outside CMake's default path.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# The grid code, shared by the plugin, the tests and the fuzz target; registrations stay
# in the plugin's own files.
add_library(lancer_volumes STATIC grid_medium.cpp majorant_grid.cpp blackbody.cpp vdb_file.cpp vdb_structure.cpp
            particle_system.cpp particle_points.cpp particle_grids.cpp)
set_target_properties(lancer_volumes PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lancer_volumes PUBLIC lancer_core OpenVDB::openvdb TBB::tbb)

lancer_add_plugin(NAME volumes
  TYPES medium:vdb medium:particles
  SOURCES plugin.cpp vdb_medium.cpp particles_medium.cpp
  LIBRARIES lancer_volumes)

# The procedural grids of the example scenes (scenes/data/cloud.vdb, plume.vdb) and of the
# benchmarks' 256^3 cloud.
add_executable(lancer_make_volume_grids ${CMAKE_SOURCE_DIR}/scenes/data/make_volume_grids.cpp)
target_link_libraries(lancer_make_volume_grids PRIVATE lancer_core OpenVDB::openvdb)
