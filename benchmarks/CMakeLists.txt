# Benchmarks: programs that print a table and, last, one JSON line. Never run by ctest.

# primary_rays: the engine's camera-ray path (render() with the "aov" integrator) against
# bare rtcIntersect1 on the same rays, scene and thread count. See README.md.
add_executable(lancer_bench_primary_rays primary_rays.cpp)
target_link_libraries(lancer_bench_primary_rays PRIVATE lancer_core embree TBB::tbb)
add_subdirectory(csg)
add_subdirectory(patches)
add_subdirectory(algebraic)
add_subdirectory(accel)
add_subdirectory(quadrics)
add_subdirectory(polygon)
add_subdirectory(hair)
add_subdirectory(volumes)
