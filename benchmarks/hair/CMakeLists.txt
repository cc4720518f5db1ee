# Hair: Embree's curve kinds against each other and against tessellated tubes of the same
# strands (bench_curves.cpp); the big render and deep shadows are bench.py (README.md).
add_executable(lancer_bench_hair_curves bench_curves.cpp ${CMAKE_SOURCE_DIR}/plugins/hair/groom.cpp
                                         ${CMAKE_SOURCE_DIR}/plugins/hair/strand_curves.cpp)
target_link_libraries(lancer_bench_hair_curves PRIVATE lancer_core embree TBB::tbb)
target_compile_definitions(lancer_bench_hair_curves PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
