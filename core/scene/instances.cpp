#include "core/scene/instances.h"

#include <cmath>

#include "core/error.h"
#include "core/geometry/surface_derivatives.h"
#include "core/plugin/registry.h"
#include "core/scene/instance_transform.h"

namespace lancer {

namespace {

// The shape of an instanced object: the prototype object's shape, seen through the
// instance's transform.
class InstancedShape final : public Shape {
 public:
  InstancedShape(const Shape* shape, const InstanceTransform* transform) : shape_(shape), xf_(transform) {}

  uint32_t attach(EmbreeScene&, uint32_t) override {
    throw Error("internal: an instanced object is attached through its instance");
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    SurfaceHit s = shape_->surfaceHit(xf_->rayToObject(ray), hit);
    xf_->hitToWorld(s);
    return s;
  }

  void addDerivatives(const RayHit& hit, SurfaceHit& s) const override {
    xf_->addDerivatives(*shape_, hit, s);
  }

  // Instances are not area lights; the area is InstanceTransform::areaScale's.
  float area() const override { return float(shape_->area() * xf_->areaScale()); }

  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    SurfaceSample s = shape_->sampleArea(u, uPick);
    xf_->sampleToWorld(s);
    return s;
  }

  std::string describe() const override { return shape_->describe(); }
  // Per-primitive attributes are the prototype's (primId and uv are its shape's own).
  bool attribute(const std::string& name, uint32_t primId, Vec2f uv, Color& value) const override {
    return shape_->attribute(name, primId, uv, value);
  }

 private:
  const Shape* shape_;
  const InstanceTransform* xf_;
};

// The shape of an instance object: it attaches the Embree instance. Its hits are resolved
// to the instanced objects by Scene::objectOf, never by this shape.
class InstanceShape final : public Shape {
 public:
  InstanceShape(Prototype* prototype, const Transform& toWorld) : prototype_(prototype), xf_(toWorld) {}

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override {
    if (!prototype_->embree->committed()) prototype_->embree->commit();
    return scene.addInstance(*prototype_->embree, xf_.toWorld, mask);
  }
  SurfaceHit surfaceHit(const Ray&, const RayHit&) const override {
    throw Error("internal: a hit on an instance is resolved by Scene::objectOf");
  }
  float area() const override { return 0; }
  SurfaceSample sampleArea(Vec2f, float) const override {
    throw Error("internal: an instance is not an area light");
  }
  std::string describe() const override {
    size_t n = prototype_->objects.size();
    return "instance of prototype '" + prototype_->name + "', " + std::to_string(n) +
           (n == 1 ? " object" : " objects");
  }

  const Prototype& prototype() const { return *prototype_; }
  const InstanceTransform& transform() const { return xf_; }

 private:
  Prototype* prototype_;
  InstanceTransform xf_;
};

std::unique_ptr<Shape> makeInstance(const Params& params, BuildContext& context) {
  std::string name = params.string("prototype");
  Prototype* prototype = context.prototype(name);
  if (!prototype) {
    std::string known;
    for (const std::string& n : context.prototypeNames()) known += (known.empty() ? "'" : ", '") + n + "'";
    params.fail("prototype",
                "unknown prototype '" + name + "' (" +
                    (known.empty() ? std::string("the scene has no \"prototypes\"") : "known: " + known) +
                    ")");
  }
  return std::make_unique<InstanceShape>(prototype, readTransform(params, "transform"));
}

// Row-major 3x3 products, in double, rounded once.
Linear3 product(const double a[9], const double b[9]) {
  Linear3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += a[3 * r + k] * b[3 * k + c];
      out.m[3 * r + c] = float(sum);
    }
  return out;
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "instance", makeInstance);

std::vector<ObjectGroup> objectGroups(const Params& root, Scene& scene, BuildContext& context) {
  std::vector<ObjectGroup> groups;
  if (root.has("prototypes")) {
    Params table = root.object("prototypes");
    for (const std::string& name : table.keys()) {
      auto prototype = std::make_unique<Prototype>();
      prototype->name = name;
      prototype->embree = scene.embree->newPrototype();
      ObjectGroup group;
      group.path = table.pathOf(name);
      group.items = table.objects(name);
      group.prototype = prototype.get();
      context.setPrototype(name, prototype.get());
      scene.prototypes.push_back(std::move(prototype));
      groups.push_back(std::move(group));
    }
  }
  ObjectGroup objects;
  objects.path = "objects";
  if (root.has("objects")) objects.items = root.objects("objects");
  groups.push_back(std::move(objects));
  return groups;
}

void addToPrototype(ObjectGroup& group, SceneObject object, const Params& params, BuildContext& context) {
  if (dynamic_cast<const InstanceShape*>(object.shape.get()))
    params.fail("type", "a prototype cannot hold instances (instancing is single-level)");
  if (!isBlack(object.material->emission))
    params.fail(params.has("material") ? "material" : "",
                "emitting materials are not supported inside prototypes (instances are not area lights)");
  if (object.shading == ShadingMode::Gouraud) {
    context.note(object.name + ": shading gouraud inside a prototype is lit per hit (as phong)");
    object.shading = ShadingMode::Phong;
  }
  Prototype& prototype = *group.prototype;
  object.geomId = object.shape->attach(*prototype.embree, object.rayMask());
  if (object.geomId != prototype.objects.size())
    throw Error("internal: Embree geometry ids are not sequential");
  prototype.objects.push_back(std::move(object));
}

void expandInstance(const Params& params, SceneObject& object) {
  auto* instance = dynamic_cast<const InstanceShape*>(object.shape.get());
  if (!instance) return;
  if (params.has("material"))
    params.fail("material", "an instance takes the materials of its prototype's objects; give them there");
  if (params.has("shading"))
    params.fail("shading", "an instance takes the shading of its prototype's objects");
  const InstanceTransform& xf = instance->transform();
  // World vectors to the prototype's space by the inverse's linear part; world normals by
  // the transpose of the forward one (as the loader's own object transforms).
  double toPrototype[9], normalToPrototype[9];
  const std::array<double, 16>& f = xf.toWorld.matrix();
  const std::array<double, 16>& inv = xf.toObject.matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      toPrototype[3 * r + c] = inv[4 * r + c];
      normalToPrototype[3 * r + c] = f[4 * c + r];
    }
  const Prototype& prototype = instance->prototype();
  object.instanced.reserve(prototype.objects.size());
  for (const SceneObject& p : prototype.objects) {
    SceneObject o;
    o.name = object.name + " > " + p.name;
    o.path = p.path;
    o.type = p.type;
    o.shape = std::make_unique<InstancedShape>(p.shape.get(), &xf);
    o.material = p.material;
    o.shading = p.shading;
    o.visibleToCamera = object.visibleToCamera && p.visibleToCamera;
    o.castsShadows = object.castsShadows && p.castsShadows;
    o.geomId = p.geomId;
    double vectors[9], normals[9];
    for (int k = 0; k < 9; ++k) vectors[k] = p.vectorToObject.m[k], normals[k] = p.normalToObject.m[k];
    o.vectorToObject = product(vectors, toPrototype);
    o.normalToObject = product(normals, normalToPrototype);
    o.hasTransform = true;
    object.instanced.push_back(std::move(o));
  }
}

}  // namespace lancer
