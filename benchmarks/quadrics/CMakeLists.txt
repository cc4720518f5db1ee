# quadric_accuracy: the analytic sphere and ellipsoid against tessellated triangles at several
# resolutions (time per ray and geometric error). Plot: plot.py. See README.md.
add_executable(lancer_bench_quadric_accuracy quadric_accuracy.cpp)
target_link_libraries(lancer_bench_quadric_accuracy PRIVATE lancer_core)
