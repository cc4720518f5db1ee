// Integrators compute the radiance along a camera ray from the built Scene.
#pragma once
#include <cstdint>
#include <initializer_list>

#include "core/sampling/sample_stream.h"
#include "core/scene/scene.h"

namespace lancer {

class Params;

// Rays traced by kind; one instance per worker thread, summed at the end, so that
// counting costs no shared memory traffic.
struct RayCounters {
  uint64_t camera = 0, shadow = 0, reflection = 0, refraction = 0, transparency = 0;
  uint64_t medium = 0;     // rays leaving a scattering event in a medium (path)
  uint64_t invalid = 0;    // rays rejected before tracing (NaN or empty interval)
  uint64_t nonFinite = 0;  // samples whose radiance was NaN or Inf (set to zero)
  RayCounters& operator+=(const RayCounters& o) {
    camera += o.camera;
    shadow += o.shadow;
    reflection += o.reflection;
    refraction += o.refraction;
    transparency += o.transparency;
    medium += o.medium;
    invalid += o.invalid;
    nonFinite += o.nonFinite;
    return *this;
  }
};

// What a camera sample yields: radiance and the first hit's data for the AOVs.
struct CameraSample {
  Color radiance;
  float alpha = 0;  // coverage: 1 when the camera ray hit something
  Color albedo;
  Vec3f normal;
  float depth = 0;
};

// A camera ray as the renderer hands it to the integrator: the ray, its differentials
// (invalid unless the analysis runs ray differentials) and, when the renderer traced it
// already in a packet with its neighbours (Accelerator::intersectPacket), its closest hit in
// scene.accelerator, alpha cut-outs not yet skipped. Integrators find the first surface
// through firstCameraHit or intersectCameraRay (core/integrators/visibility.h), which use
// that hit when there is one.
struct CameraRay {
  Ray ray;
  RayDifferential differential;
  bool traced = false;  // found and hit hold the packet's result
  bool found = false;
  RayHit hit;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // False for integrators that trace camera rays only: the analysis then calls for
  // no lighting effect at all.
  virtual bool usesLighting() const { return true; }
  // The effects this integrator carries out in this scene (b.handle), those it cannot
  // (b.block, with the reason), and those it calls for itself (b.request). Called by the
  // analysis after the core has declared the report's entries and before the scene's
  // parts declare what they need. An effect that nothing handles does not run, and the
  // report says so: a plugin integrator that handles no medium renders media as vacuum.
  virtual void declareEffects(EffectsBuilder&, const Scene&) const {}
  // Called by render(), once per render before the first tile, after the passes: the
  // scene is built, analysed and its pass results are available.
  virtual void prepare(const Scene&) {}
  virtual CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream& samples,
                             RayCounters& counters) const = 0;
  // True when trace() finds the camera ray's first surface through firstCameraHit or
  // intersectCameraRay: the renderer then traces camera rays in packets of 16 (4 x 4 pixels
  // at one sample index), which share Embree's traversal.
  virtual bool takesTracedCameraRays() const { return false; }

  // The keys every integrator shares: type, max_depth (ray segments, camera ray
  // included) and min_contribution. Factories call it first.
  void readCommon(const Params& params);
  IntegratorSettings settings;
  // Why no segment follows the camera ray (no lighting, or max_depth < 2), or "".
  std::string noSecondaryRaysReason() const;

 protected:
  // Whether a segment follows the camera ray (lighting and max_depth >= 2); when not,
  // blocks `effects` with the reason ("max_depth 1 leaves no segment after the camera ray").
  bool declareSecondaryRays(EffectsBuilder& b, std::initializer_list<const char*> effects) const;
};

}  // namespace lancer
