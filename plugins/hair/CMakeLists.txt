lancer_add_plugin(NAME hair
  TYPES shape:hair material:kajiya_kay material:hair pass:deep_shadows shadow_method:deep_shadows
  SOURCES plugin.cpp hair_shape.cpp strand_curves.cpp strand_files.cpp groom.cpp kajiya_kay.cpp hair_material.cpp
          deep_shadow_map.cpp deep_shadows_pass.cpp
  LIBRARIES TBB::tbb)
