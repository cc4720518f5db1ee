# Free-form surfaces: the Bezier teapot (bezier_patch by bounding-sphere size, with and
# without Newton, against tessellated triangles) and subdiv against Embree's own subdivision
# geometry. Both load their plugin through the registry, as a scene would.
add_executable(lancer_bench_patches bench_patches.cpp ${CMAKE_SOURCE_DIR}/plugins/patches/patch_file.cpp)
target_link_libraries(lancer_bench_patches PRIVATE lancer_core embree TBB::tbb)
target_compile_definitions(lancer_bench_patches PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(lancer_bench_patches lancer_plugin_patches)

add_executable(lancer_bench_subdiv bench_subdiv.cpp)
target_link_libraries(lancer_bench_subdiv PRIVATE lancer_core embree TBB::tbb)
target_compile_definitions(lancer_bench_subdiv PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(lancer_bench_subdiv lancer_plugin_subdiv)
