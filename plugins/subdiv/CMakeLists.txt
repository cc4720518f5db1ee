# OpenSubdiv 3.5 from Debian: its OpenSubdivConfig.cmake names a static libosdCPU.a that the
# package does not ship, so find the shared library and the headers directly.
find_library(LANCER_OSD_CPU_LIBRARY osdCPU REQUIRED)
find_path(LANCER_OSD_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)

lancer_add_plugin(NAME subdiv
  TYPES shape:subdiv
  SOURCES plugin.cpp subdiv.cpp subdiv_mesh.cpp polygon_obj.cpp
  LIBRARIES ${LANCER_OSD_CPU_LIBRARY})
target_include_directories(lancer_plugin_subdiv SYSTEM PRIVATE ${LANCER_OSD_INCLUDE_DIR})
