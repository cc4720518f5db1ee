lancer_add_plugin(NAME textures
  TYPES texture:checker
  SOURCES plugin.cpp checker.cpp)
