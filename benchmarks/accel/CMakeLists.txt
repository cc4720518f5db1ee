# lancer_bench_accel: the accel plugin's bvh, octree and grid against Embree (build time,
# memory, primary and incoherent rays per second, closest and any hit). See
# docs/accelerators.md; plot.py draws the chart from the JSON it writes.
add_executable(lancer_bench_accel accel.cpp)
target_link_libraries(lancer_bench_accel PRIVATE lancer_core embree TBB::tbb)
target_compile_definitions(lancer_bench_accel PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(lancer_bench_accel lancer_plugin_accel)
