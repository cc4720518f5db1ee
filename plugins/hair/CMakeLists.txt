lancer_add_plugin(NAME hair
  TYPES
  SOURCES plugin.cpp)
