# The install tree is the Python package `lancer` (what `pip install .` puts into
# site-packages through scikit-build-core, pyproject.toml):
#
#   lancer/__init__.py, batch.py, ...        the pure-Python package
#   lancer/_lancer.*.so                      the module          (RPATH $ORIGIN/lib)
#   lancer/lib/liblancer_core.so             the core
#   lancer/lib/lancer/plugins/*.so, *.types  the plugins         (RPATH $ORIGIN/../..)
#   lancer/lib/lancer/ocio/config.ocio       the colour config
#   lancer/bin/lancer                        the command line    (RPATH $ORIGIN/../lib)
#
# The core finds its plugins and the OCIO config relative to its own library, as in the
# build tree (core/paths.cpp), so the layout below lib/ is the build tree's. Every other
# library comes from the system (Debian 12's runtime packages, docs/batch.md).
set(LANCER_PACKAGE lancer)

install(TARGETS lancer_core LIBRARY DESTINATION ${LANCER_PACKAGE}/lib)
install(FILES ${CMAKE_BINARY_DIR}/lib/lancer/ocio/config.ocio DESTINATION ${LANCER_PACKAGE}/lib/lancer/ocio)

get_property(_plugins GLOBAL PROPERTY LANCER_PLUGIN_TARGETS)
foreach(plugin ${_plugins})
  get_target_property(_dir ${plugin} LIBRARY_OUTPUT_DIRECTORY)
  if(_dir STREQUAL LANCER_PLUGIN_DIR)  # not the test plugins, built elsewhere
    set_target_properties(${plugin} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${plugin} LIBRARY DESTINATION ${LANCER_PACKAGE}/lib/lancer/plugins)
    get_target_property(_name ${plugin} OUTPUT_NAME)
    install(FILES ${LANCER_PLUGIN_DIR}/${_name}.types DESTINATION ${LANCER_PACKAGE}/lib/lancer/plugins)
  endif()
endforeach()

set_target_properties(_lancer PROPERTIES INSTALL_RPATH "$ORIGIN/lib")
install(TARGETS _lancer LIBRARY DESTINATION ${LANCER_PACKAGE})
file(GLOB _python_sources ${CMAKE_SOURCE_DIR}/python/lancer/*.py)
install(FILES ${_python_sources} DESTINATION ${LANCER_PACKAGE})

set_target_properties(lancer PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
install(TARGETS lancer RUNTIME DESTINATION ${LANCER_PACKAGE}/bin)
