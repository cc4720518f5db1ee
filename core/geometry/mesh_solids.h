// Solid views (core/geometry/solid.h) of the core's closed triangle shapes, so that a
// "box" and a closed "mesh" can be CSG operands. Both stay TriangleMeshes: Embree renders
// them as triangles exactly as before; only Shape::solid() is new.
//  - box: exact slabs in double, in the box's object space (Kajiya's slabs).
//  - mesh: every triangle tested in double with the watertight test of Woop, Benthin and
//    Wald (2013) against the mesh's world-space float vertices; solid() is null unless the
//    mesh is closed (every edge of the position-welded mesh used once in each direction).
#pragma once
#include <memory>
#include <string>

#include "core/geometry/mesh_data.h"
#include "core/geometry/shape.h"

namespace lancer {

// `mesh` is the box's 12 triangles as makeBox lays them out (faces +x, -x, +y, -y, +z, -z,
// two triangles each); lo and hi are its object-space corners.
std::unique_ptr<Shape> makeBoxShape(MeshData mesh, const Vec3d& lo, const Vec3d& hi, const Transform& toWorld);
// A triangle mesh whose solid() checks closedness on first use.
std::unique_ptr<Shape> makeMeshShape(MeshData mesh, const Transform& toWorld, std::string description);

}  // namespace lancer
