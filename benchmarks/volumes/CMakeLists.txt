# Particle systems: one frame of a 100,000-births-a-frame fire simulated, drawn as points
# and streaks, rasterized into grids and rendered through the engine (bench_particles.cpp).
add_executable(lancer_bench_particles bench_particles.cpp)
target_link_libraries(lancer_bench_particles PRIVATE lancer_volumes)
target_compile_definitions(lancer_bench_particles PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
