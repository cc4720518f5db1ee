lancer_add_plugin(NAME hair
  TYPES pass:deep_shadows shadow_method:deep_shadows
  SOURCES plugin.cpp deep_shadow_map.cpp deep_shadows_pass.cpp
  LIBRARIES TBB::tbb)
