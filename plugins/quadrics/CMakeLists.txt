lancer_add_plugin(NAME quadrics
  TYPES shape:quadric shape:polygon
  SOURCES plugin.cpp quadric.cpp polygon.cpp)
