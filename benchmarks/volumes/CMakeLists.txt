# Volumes: lancer_vdb_to_vol writes an OpenVDB grid as Mitsuba 3's dense .vol for the peer
# benchmark; the sweeps are bench.py (README.md). OpenVDB comes with lancer_volumes.
add_executable(lancer_vdb_to_vol vdb_to_vol.cpp)
target_link_libraries(lancer_vdb_to_vol PRIVATE lancer_volumes)

# Particle systems: one frame of a 100,000-births-a-frame fire simulated, drawn as points
# and streaks, rasterized into grids and rendered through the engine (bench_particles.cpp).
add_executable(lancer_bench_particles bench_particles.cpp)
target_link_libraries(lancer_bench_particles PRIVATE lancer_volumes)
target_compile_definitions(lancer_bench_particles PRIVATE LANCER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
