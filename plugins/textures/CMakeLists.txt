lancer_add_plugin(NAME textures
  TYPES texture:checker texture:noise texture:fbm texture:turbulence texture:marble texture:wood
        texture:regular texture:waves texture:image texture:attribute
  SOURCES plugin.cpp checker.cpp solid.cpp noise_texture.cpp fbm.cpp turbulence.cpp
          marble.cpp wood.cpp regular.cpp waves.cpp attribute.cpp
          image_texture.cpp projection.cpp color_spaces.cpp texture_cache.cpp texture_system.cpp
  LIBRARIES OpenImageIO::OpenImageIO PkgConfig::OCIO)
