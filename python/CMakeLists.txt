# The Python package: the compiled _lancer module and the pure-Python lancer package,
# assembled in build/python/lancer (which `make` links into the venv).
set(LANCER_PY_DIR ${CMAKE_BINARY_DIR}/python/lancer)
pybind11_add_module(_lancer module.cpp)
target_link_libraries(_lancer PRIVATE lancer_core)
set_target_properties(_lancer PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${LANCER_PY_DIR}
                                         BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
file(GLOB LANCER_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lancer/*.py)
foreach(src ${LANCER_PY_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${LANCER_PY_DIR}/${name} COPYONLY)
endforeach()
