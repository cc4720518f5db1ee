# lancer_add_plugin(NAME name TYPES t1 t2 ... SOURCES a.cpp ... [LIBRARIES ...])
#
# Builds plugins/NAME as a shared library in the plugin folder and writes beside it
# NAME.types, the list of type names it provides, one per line. The core reads these
# lists to know which library to load when a scene names a type, without loading any.
function(lancer_add_plugin)
  cmake_parse_arguments(P "" "NAME;DIR" "TYPES;SOURCES;LIBRARIES" ${ARGN})
  if(NOT P_DIR)
    set(P_DIR ${LANCER_PLUGIN_DIR})
  endif()
  add_library(lancer_plugin_${P_NAME} MODULE ${P_SOURCES})
  # Every plugin, for targets that load them at run time (tests/fuzz: lancer_fuzz_targets).
  set_property(GLOBAL APPEND PROPERTY LANCER_PLUGIN_TARGETS lancer_plugin_${P_NAME})
  target_link_libraries(lancer_plugin_${P_NAME} PRIVATE lancer_core ${P_LIBRARIES})
  set_target_properties(lancer_plugin_${P_NAME} PROPERTIES
    PREFIX "" OUTPUT_NAME ${P_NAME} LIBRARY_OUTPUT_DIRECTORY ${P_DIR})
  list(JOIN P_TYPES "\n" _types)  # each "category:type", e.g. texture:checker
  file(GENERATE OUTPUT ${P_DIR}/${P_NAME}.types CONTENT "${_types}\n")
endfunction()
