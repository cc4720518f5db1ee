lancer_add_plugin(NAME hair
  TYPES shape:hair material:kajiya_kay material:hair
  SOURCES plugin.cpp hair_shape.cpp strand_files.cpp groom.cpp kajiya_kay.cpp hair_material.cpp)
