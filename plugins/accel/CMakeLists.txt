lancer_add_plugin(NAME accel
  TYPES accelerator:bvh accelerator:octree accelerator:grid
  SOURCES plugin.cpp common.cpp bvh.cpp octree.cpp grid.cpp
  LIBRARIES TBB::tbb)
