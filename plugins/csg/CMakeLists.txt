lancer_add_plugin(NAME csg
  TYPES shape:csg
  SOURCES plugin.cpp csg.cpp)
