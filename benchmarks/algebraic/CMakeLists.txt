# torus_accuracy: the analytic torus against tessellated triangles and the implicit torus
# at several tolerances (time per ray and geometric error). Plot: plot.py. See README.md.
add_executable(lancer_bench_torus_accuracy torus_accuracy.cpp)
target_link_libraries(lancer_bench_torus_accuracy PRIVATE lancer_core embree)
