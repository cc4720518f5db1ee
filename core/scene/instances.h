// Prototypes and instances, the loader's side (scene keys in docs/scene_format.md):
//
//   "prototypes": {"tree": [{"type": "mesh", "file": "tree.ply", "material": "bark"}]},
//   "objects": [{"type": "instance", "prototype": "tree", "transform": [{"translate": [3, 0, 0]}]}]
//
// Each prototype's objects are built once, into an Embree scene of their own
// (EmbreeScene::newPrototype); an instance object places that scene with its transform
// (an Embree instance: the geometry and its BVH are shared, so memory stays near one copy).
// A hit on an instance resolves, through Scene::objectOf, to an instanced object: the
// prototype object's material and shading, and an InstancedShape whose surfaceHit moves
// the ray into the prototype's space, asks the prototype's shape, and moves the hit
// (p, pError, ng, ns, dpdu, dpdv, dndu, dndv) back to world space. objectP stays the
// prototype object's own, so solid textures repeat identically on every instance.
//
// Limits: single level (a prototype holds no instances, Embree 3 is built here with one
// instance level); no emitting materials inside prototypes (instances are not area
// lights); `shading: gouraud` inside a prototype is lit per hit (as phong), since its
// vertices are in the prototype's space; plugin accelerators refuse instances.
#pragma once
#include <string>
#include <vector>

#include "core/plugin/build_context.h"
#include "core/scene/scene.h"

namespace lancer {

// The lists of objects the loader builds, in order: each prototype's, then "objects".
struct ObjectGroup {
  std::string path;  // "prototypes.tree" or "objects", for default names
  std::vector<Params> items;
  Prototype* prototype = nullptr;  // null: the scene's own objects
};

// Reads the top-level "prototypes" table (creating each Prototype in scene.prototypes and
// registering it with the context for instance objects), and returns the groups.
std::vector<ObjectGroup> objectGroups(const Params& root, Scene& scene, BuildContext& context);

// Attaches a built object to its prototype's Embree scene, after the checks a prototype
// object needs (no instance inside, no emission; gouraud falls back to phong).
void addToPrototype(ObjectGroup& group, SceneObject object, const Params& params, BuildContext& context);

// For an instance object (its shape an InstanceShape): refuses the keys an instance does
// not take (material, shading) and fills object.instanced. Does nothing for other objects.
void expandInstance(const Params& params, SceneObject& object);

}  // namespace lancer
