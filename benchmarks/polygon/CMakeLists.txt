# polygon_inclusion: crossing number against angle sum (plugin quadrics' polygon), ns per test
# and per ray for n = 3, 8, 32, 128. See README.md.
add_executable(lancer_bench_polygon_inclusion polygon_inclusion.cpp)
target_link_libraries(lancer_bench_polygon_inclusion PRIVATE lancer_core)
