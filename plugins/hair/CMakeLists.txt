lancer_add_plugin(NAME hair
  TYPES material:hair
  SOURCES plugin.cpp hair_material.cpp)
