# Implicit surfaces F(x,y,z) = 0 ("implicit"): expressions (compiled, differentiated by
# dual numbers) and Wyvill blobs, by sphere tracing. Shares SurfaceShape with plugins/algebraic.
lancer_add_plugin(NAME implicit
  TYPES shape:implicit
  SOURCES plugin.cpp implicit.cpp expression.cpp)
