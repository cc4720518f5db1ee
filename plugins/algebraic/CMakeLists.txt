# Polynomial surfaces: "algebraic" (terms a x^i y^j z^k, degree <= 8) and "torus" (its
# best-known quartic), sharing one double-precision root finder (polynomial.h).
lancer_add_plugin(NAME algebraic
  TYPES shape:algebraic shape:torus
  SOURCES plugin.cpp algebraic.cpp torus.cpp)
