lancer_add_plugin(NAME patches
  TYPES shape:bezier_patch
  SOURCES plugin.cpp bezier_patch.cpp patch_file.cpp)
