// "particles": a Reeves particle system (Reeves 1983; the seed's 3.7.2), simulated up to
// the scene's `frame` and rendered either as light-emitting points added into the image
// (the seed's fire and fireworks) or rasterized into VDB grids and rendered as a medium.
//
//   "media": {"fire": {"type": "particles", "seed": 3, "rendering": "points",
//     "emitter": {"shape": "circle", "center": [0, 0, 0], "radius": 0.4,
//                 "normal": [0, 1, 0], "ejection_angle": 20},
//     "birth": {"mean": 400, "variation": 100, "rate": 0, "reference_frame": 0, "frames": [0, 1000]},
//     "speed": {"mean": 0.05, "variation": 0.02},
//     "size": {"mean": 0.02, "variation": 0.005, "rate": -0.0005},
//     "color": {"mean": [4, 1.6, 0.4], "variation": [1, 0.4, 0], "rate": [-0.1, -0.08, -0.02]},
//     "transparency": {"mean": 0.2, "variation": 0.1, "rate": 0.03},
//     "lifetime": {"mean": 24, "variation": 8},
//     "forces": {"gravity": [0, 0.002, 0], "wind": [0.01, 0, 0], "drag": 0.05}}}
//
// Keys (frames are the unit of time: speeds are per frame, accelerations per frame^2):
//   seed        the counter-based generator's seed (default 0)
//   emitter     the generation shape (Fig 3.7-1): "shape" "sphere" (center, radius:
//               uniform in the ball, moving outward), "circle" (center, radius, normal,
//               ejection_angle), "rectangle" (center, size [w, h], normal, u (the direction
//               of the w edge; default any), ejection_angle). Circle and rectangle particles
//               leave in a direction uniform in the cone of half-angle ejection_angle
//               (degrees, default 0: along normal, default +y; the seed's circle lies in its
//               xy plane with z up, lancer is y up)
//   birth       NP_f = MP_f + RANDOM VP_f with mean = MP_f0, variation = VP_f, rate = dMP
//               and reference_frame = f0 (MP_f = MP_f0 + dMP (f - f0)); frames [first, last]
//               the frames with births (default from 0 on). per_screen_area: true makes
//               mean, variation and rate per pixel of S, the screen area of the emitter's
//               bounding sphere (pi r^2, r its projected radius in pixels, at least 1),
//               measured with the rendered frame's camera: NP_f = (MP_sf + RANDOM VP_sf) S
//   speed, size, transparency, lifetime
//               a number (the mean) or {"mean", "variation", "rate"}: the value at birth is
//               mean + RANDOM variation, and it changes by rate each frame (speed has no
//               rate: its change is the forces'; lifetime's rate is -1 by the law: a
//               particle dies when its lifetime reaches 0). size in scene units (default
//               0.01), transparency in [0, 1] (default 0), lifetime in frames (required)
//   color       a colour (the mean) or {"mean", "variation", "rate"} (RGB): the particle's
//               radiance before its transparency (default 1)
//   forces      gravity (an acceleration), wind (a velocity) and drag (in [0, 1]): each
//               frame v += gravity + drag (wind - v)
//   rendering   "points" (default): light added into the image after the tiles
//               (particle_points.h has the maths and the streaks of camera.shutter), with
//                 brightness   multiplies every particle's radiance (default 1);
//               "grid": the particles' mass and brightness rasterized into density and
//               emission grids (particle_grids.h) and rendered as a grid medium, with
//                 voxel_size   the grids' voxel edge (default: the mean size)
//               and the grid medium's keys (grid_medium.h: scale, sigma_a, sigma_s, phase,
//               emission, transform, majorant, ...). Place it like any medium: the interior
//               of a null-material box around it, or the camera's medium.
//
// The law and its determinism are in particle_system.h; docs/particles.md has the user
// guide and the measured figures. As a points medium it is empty (vacuum) to rays.
#include <cstdio>

#include "core/camera/camera.h"
#include "core/effects/effects.h"
#include "core/error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/particle_grids.h"
#include "plugins/volumes/particle_points.h"
#include "plugins/volumes/particle_system.h"

namespace lancer {

namespace {

using namespace particles;

// S: the screen area in pixels of the emitter's bounding sphere, as this frame's camera sees it.
double screenArea(const Spec& spec, const BuildContext& context) {
  const Camera* camera = context.camera();
  Vec2f film;
  float perUnit;
  if (!camera || !camera->project(spec.emitter.center, film, perUnit)) return 0;
  double r = std::max(1.0, double(spec.emitter.boundingRadius()) * perUnit);
  return kPi * r * r;
}

std::shared_ptr<const Frame> simulateFrame(const Spec& spec, const Params& params, BuildContext& context,
                                           bool grids) {
  int frame = context.frame();
  double area = spec.births.perScreenArea ? screenArea(spec, context) : 0.0;
  try {
    return std::make_shared<const Frame>(simulate(spec, frame, area, [&](int64_t living) {
      uint64_t bytes = saturatingMul(uint64_t(living), sizeof(Particle));
      if (grids) bytes = saturatingAdd(bytes, rasterBytes(living));
      context.reserveMemory(
          params, "birth", bytes,
          "the " + std::to_string(living) + " particles alive at frame " + std::to_string(frame));
    }));
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(params.file(), 0) == 0) throw;  // already names its file and path
    params.fail("birth", e.what());
  }
}

// The points rendering: an empty medium (its particles are drawn by an image pass).
class ParticlePointsMedium final : public Medium {
 public:
  explicit ParticlePointsMedium(std::string description) : description_(std::move(description)) {}
  void majorants(const Vec3f&, const Vec3f&, float, MajorantVisitor&) const override {}
  MediumProperties at(const Vec3f&) const override { return {}; }
  const PhaseFunction& phase() const override { return phase_; }
  bool scatters() const override { return false; }
  std::string describe() const override { return description_; }
  // Drawn after the tiles, whoever names it: nothing for the integrator to track.
  void declareEffects(EffectsBuilder&, const std::string&) const override {}

 private:
  std::string description_;
  HenyeyGreenstein phase_{0.0f};
};

std::unique_ptr<Medium> makeParticles(const Params& params, BuildContext& context) {
  params.ignore("type");
  Spec spec = readSpec(params);
  std::string rendering = params.choice("rendering", {"points", "grid"}, "points");
  char describe[160];
  if (rendering == "points") {
    float brightness = float(params.nonNegative("brightness", 1.0));
    auto frame = simulateFrame(spec, params, context, false);
    std::snprintf(describe, sizeof describe, "particles (points, %zu alive at frame %d)",
                  frame->particles.size(), frame->frame);
    auto pass = std::make_shared<PointsPass>(frame, brightness);
    pass->name = params.path();
    pass->type = "particles";
    context.addImagePass(pass);
    return std::make_unique<ParticlePointsMedium>(describe);
  }
  float voxelSize = float(params.positive("voxel_size", std::max(1e-6, double(spec.size.mean))));
  GridMediumOptions options = readGridMediumOptions(params);
  std::shared_ptr<const Frame> frame = simulateFrame(spec, params, context, true);
  std::snprintf(describe, sizeof describe, "particles '%s' (frame %d, %zu alive)", params.path().c_str(),
                frame->frame, frame->particles.size());
  VolumeGrids grids = particles::rasterize(*frame, voxelSize, describe);
  frame.reset();  // the grids are all the medium keeps
  return makeGridMedium(std::move(grids), std::move(options), params, context);
}

}  // namespace

LANCER_REGISTER_TYPE(Medium, "particles", makeParticles);

}  // namespace lancer
