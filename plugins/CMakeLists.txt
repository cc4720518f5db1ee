# One line per plugin. A plugin's folder holds its sources and a CMakeLists.txt that
# calls lancer_add_plugin() (cmake/LancerPlugin.cmake).
add_subdirectory(textures)
add_subdirectory(csg)
add_subdirectory(quadrics)
add_subdirectory(patches)
add_subdirectory(algebraic)
add_subdirectory(implicit)
add_subdirectory(accel)
add_subdirectory(subdiv)
add_subdirectory(hair)
add_subdirectory(volumes)
add_subdirectory(radiosity)
add_subdirectory(lsystem)
