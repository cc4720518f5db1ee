# Volumes: lancer_vdb_to_vol writes an OpenVDB grid as Mitsuba 3's dense .vol for the peer
# benchmark; the sweeps are bench.py (README.md). OpenVDB comes with lancer_volumes.
add_executable(lancer_vdb_to_vol vdb_to_vol.cpp)
target_link_libraries(lancer_vdb_to_vol PRIVATE lancer_volumes)
