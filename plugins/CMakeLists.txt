# One line per plugin. A plugin's folder holds its sources and a CMakeLists.txt that
# calls lancer_add_plugin() (cmake/LancerPlugin.cmake).
add_subdirectory(textures)
