# The grammar, the turtle and the plant geometry, shared by the plugin and the tests;
# registrations stay in the plugin's own files.
add_library(lancer_lsystem STATIC expression.cpp grammar.cpp timed.cpp turtle.cpp fractal_tree.cpp plant_shape.cpp)
set_target_properties(lancer_lsystem PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lancer_lsystem PUBLIC lancer_core)

lancer_add_plugin(NAME lsystem
  TYPES shape:lsystem shape:tree
  SOURCES plugin.cpp lsystem_shape.cpp
  LIBRARIES lancer_lsystem)
