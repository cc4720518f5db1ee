# csg_cost: a CSG tree's cost per ray against its leaves alone (see csg_cost.cpp).
add_executable(lancer_bench_csg csg_cost.cpp)
target_link_libraries(lancer_bench_csg PRIVATE lancer_core)
