#include "core/lights/area_light.h"

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

AreaLight::AreaLight(const Shape* shape, const Color& radiance, bool twoSided, int samples)
    : shape_(shape), radiance_(radiance), twoSided_(twoSided), samples_(samples) {
  type = "area";
}

bool AreaLight::sample(const Vec3f& p, SampleStream& samples, LightSample& out) const {
  Vec2f u = samples.next2D();
  float pick = samples.next1D();
  SurfaceSample s = shape_->sampleArea(u, pick);
  Vec3f d = s.p - p;
  float r2 = lengthSquared(d);
  if (r2 == 0) return false;
  float r = std::sqrt(r2);
  out.wi = d / r;
  float cosLight = -dot(s.n, out.wi);
  if (twoSided_) cosLight = std::abs(cosLight);
  if (cosLight <= 0) return false;
  out.distance = r;
  out.value = radiance_ * (cosLight * shape_->area() / r2);
  out.pLight = s.p;
  out.pLightError = s.pError;
  out.nLight = s.n;
  return true;
}

namespace {

std::unique_ptr<Light> makeArea(const Params& params, BuildContext& context) {
  Params shapeParams = params.object("shape");
  std::unique_ptr<Shape> shape = context.create<Shape>(TypeCategory::Shape, shapeParams);
  Color radiance = params.color("radiance");
  bool twoSided = params.boolean("two_sided", false);
  int samples = params.integer("samples", 1, 1);
  auto light = std::make_unique<AreaLight>(shape.get(), radiance, twoSided, samples);
  light->shadows = params.boolean("shadows", true);
  light->name = params.string("name", "");
  params.ignore("type");
  context.addEmitter({std::move(shape), radiance, twoSided, light->name});
  return light;
}

}  // namespace

LANCER_REGISTER_TYPE(Light, "area", makeArea);

}  // namespace lancer
