# The meshing, form factors, solvers and bake, shared by the plugin, the tests and the
# benchmarks; registrations stay in the plugin's own files.
add_library(lancer_radiosity STATIC patches.cpp hemicube.cpp form_factors.cpp solvers.cpp lightmap.cpp bake.cpp)
set_target_properties(lancer_radiosity PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lancer_radiosity PUBLIC lancer_core TBB::tbb OpenImageIO::OpenImageIO)

lancer_add_plugin(NAME radiosity
  TYPES pass:radiosity integrator:radiosity
  SOURCES plugin.cpp radiosity_pass.cpp radiosity_integrator.cpp
  LIBRARIES lancer_radiosity)
