// Reeves particle systems (plugins/volumes: particle_system, particle_points, particle_grids,
// particles_medium). Each test has a control that shows it can fail.
//
//   - Particles.BirthCountsFollowTheLaw: NP_f = MP_f + RANDOM VP_f over 20,000 frames has the
//     mean MP and the variance VP^2/3 + 1/6 (the stochastic rounding's 1/6), each within 4
//     standard errors. Control: the same statistics of a law with a 10% larger VP, or a mean
//     off by 1, fall outside. Then MP_f = MP_f0 + dMP (f - f0) (a least-squares slope within
//     4 standard errors of dMP), and per screen area NP scales with S.
//   - Particles.LifetimeAndDeath: a particle of lifetime L is shown at frames g .. g+L-1 and
//     no later; the number alive is the births of the last L frames. Control: L + 1 frames.
//   - Particles.GenerationShapes: sphere (in the ball, moving outward), circle and rectangle
//     (on the shape, directions in the ejection cone and reaching near its edge).
//     Control: a narrower cone than the one asked for is exceeded.
//   - Particles.Determinism: a frame is the same simulated alone, after other frames, on 1
//     or 2 threads; it matches an independent step-by-step simulation (Reeves' loop:
//     birth, death, motion over frames 0..f) particle for particle. Control: another seed.
//   - Particles.RasterizationConservesMass: the density grid's mass is the particles' mass
//     within 1e-5 (relative). Control: OpenVDB's rasterizeTrilinear (a weighted average)
//     is off by far more.
//   - Particles.PointsAddTheirFluxWithDepthTest: a drawn particle adds pi r^2 L into the
//     image (points and streaks alike); behind a surface it adds nothing, in front of it
//     all; a silhouette pixel lets the uncovered part through. Control: the flux of a
//     particle of another size.
//   - Particles.BadInputNamesFileAndPath: one line each, "test: media.fire.KEY: ...".
#include <tbb/task_arena.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "core/camera/camera.h"
#include "core/film/film.h"
#include "core/render/film_layer.h"
#include "core/sampling/warps.h"
#include "plugins/volumes/particle_grids.h"
#include "plugins/volumes/particle_points.h"
#include "plugins/volumes/particle_system.h"
#include "test_helpers.h"

using namespace lancer;
using namespace lancer::particles;

namespace {

Spec basicSpec() {
  Spec s;
  s.seed = 11;
  s.emitter.shape = EmitterShape::Circle;
  s.emitter.radius = 0.5f;
  s.emitter.ejectionAngle = 20;
  orthonormalBasis(s.emitter.normal, s.emitter.u, s.emitter.v);
  s.births.mean = 40;
  s.births.variation = 12;
  s.speed = {0.05f, 0.01f, 0};
  s.size = {0.02f, 0.005f, -0.0005f};
  s.transparency = {0.2f, 0.1f, 0.02f};
  s.lifetime = {12, 4, 0};
  s.color = {Color(2, 1, 0.5f), Color(0.5f, 0.2f, 0.1f), Color(-0.05f, -0.05f, -0.02f)};
  s.gravity = Vec3f(0, -0.002f, 0);
  s.wind = Vec3f(0.02f, 0, 0);
  s.drag = 0.1f;
  return s;
}

struct Moments {
  double mean = 0, variance = 0;
};
Moments moments(const std::vector<double>& x) {
  Moments m;
  for (double v : x) m.mean += v;
  m.mean /= double(x.size());
  for (double v : x) m.variance += (v - m.mean) * (v - m.mean);
  m.variance /= double(x.size() - 1);
  return m;
}

std::vector<double> counts(const Spec& spec, int frames, double area = 0) {
  std::vector<double> n;
  for (int f = 0; f < frames; ++f) n.push_back(double(birthCount(spec, f, area)));
  return n;
}

// Whether counts of `spec` match the law of (mean, variation): mean within 4 standard
// errors, variance within 4 standard errors of the sample variance (a uniform law's
// kurtosis is 1.8: Var(s^2) = sigma^4 (1.8 - 1) / n).
bool matchesLaw(const std::vector<double>& n, double mean, double variation) {
  Moments m = moments(n);
  double variance = variation * variation / 3 + 1.0 / 6;
  double seMean = std::sqrt(variance / double(n.size()));
  double seVariance = variance * std::sqrt(0.8 / double(n.size()));
  INFO("mean " << m.mean << " vs " << mean << " (se " << seMean << "), variance " << m.variance << " vs "
               << variance << " (se " << seVariance << ")");
  return std::abs(m.mean - mean) < 4 * seMean && std::abs(m.variance - variance) < 4 * seVariance;
}

bool sameParticle(const Particle& a, const Particle& b) {
  return a.birthFrame == b.birthFrame && a.index == b.index && a.position == b.position &&
         a.velocity == b.velocity && a.color == b.color && a.size == b.size &&
         a.transparency == b.transparency && a.lifetime == b.lifetime;
}

}  // namespace

TEST_CASE("Particles.BirthCountsFollowTheLaw") {
  Spec spec = basicSpec();
  spec.births.mean = 200;
  spec.births.variation = 60;
  const int frames = 20000;
  std::vector<double> n = counts(spec, frames);
  CHECK(matchesLaw(n, 200, 60));
  // Controls: the same counts against a 10% wider law, and against a mean off by one.
  CHECK_FALSE(matchesLaw(n, 200, 66));
  CHECK_FALSE(matchesLaw(n, 201, 60));
  Spec wider = spec;
  wider.births.variation = 66;
  CHECK_FALSE(matchesLaw(counts(wider, frames), 200, 60));

  // MP_f = MP_f0 + dMP (f - f0): the least-squares slope of the counts.
  Spec growing = spec;
  growing.births.mean = 100;
  growing.births.rate = 0.05;
  growing.births.referenceFrame = 1000;
  std::vector<double> g = counts(growing, frames);
  double sf = 0, sn = 0, sff = 0, sfn = 0;
  for (int f = 0; f < frames; ++f) {
    sf += f, sn += g[size_t(f)], sff += double(f) * f, sfn += f * g[size_t(f)];
  }
  double slope = (frames * sfn - sf * sn) / (frames * sff - sf * sf);
  double intercept = (sn - slope * sf) / frames;
  double seSlope = std::sqrt((60.0 * 60 / 3 + 1.0 / 6) / (sff - sf * sf / frames));
  CHECK(std::abs(slope - 0.05) < 4 * seSlope);
  CHECK(std::abs(intercept - (100 - 0.05 * 1000)) < 4 * seSlope * frames);  // MP_0 = 50
  CHECK(std::abs(slope - 0.055) > 4 * seSlope);                             // control

  // Per screen area: (MP_sf + RANDOM VP_sf) S.
  Spec perArea = spec;
  perArea.births.perScreenArea = true;
  perArea.births.mean = 0.5;
  perArea.births.variation = 0.1;
  CHECK(matchesLaw(counts(perArea, frames, 400), 200, 40));
  CHECK_FALSE(matchesLaw(counts(perArea, frames, 440), 200, 40));

  // Births only in `frames`.
  Spec window = spec;
  window.births.first = 5;
  window.births.last = 7;
  CHECK(birthCount(window, 4, 0) == 0);
  CHECK(birthCount(window, 5, 0) > 0);
  CHECK(birthCount(window, 8, 0) == 0);
}

TEST_CASE("Particles.LifetimeAndDeath") {
  Spec spec = basicSpec();
  spec.lifetime = {5, 0, 0};
  Particle p;
  for (int f = 0; f < 5; ++f) CHECK(particleAt(spec, 3, 0, 3 + f, p));
  CHECK_FALSE(particleAt(spec, 3, 0, 8, p));
  CHECK(particleAt(spec, 3, 0, 7, p));
  CHECK(p.lifetime == 1);
  // Alive at f: the births of frames f-4 .. f.
  const int f = 30;
  int64_t expected = 0, control = 0;
  for (int g = f - 4; g <= f; ++g) expected += birthCount(spec, g, 0);
  control = expected + birthCount(spec, f - 5, 0);
  particles::Frame frame = simulate(spec, f, 0);
  CHECK(int64_t(frame.particles.size()) == expected);
  CHECK(int64_t(frame.particles.size()) != control);
  for (const Particle& q : frame.particles) CHECK(q.lifetime > 0);
}

TEST_CASE("Particles.GenerationShapes") {
  Spec spec = basicSpec();
  spec.speed = {1, 0, 0};
  spec.emitter.center = Vec3f(1, 2, 3);
  auto births = [&](const Spec& s) {
    std::vector<Particle> out;
    for (uint32_t i = 0; i < 4000; ++i) {
      Particle p;
      REQUIRE(particleAt(s, 0, i, 0, p));
      out.push_back(p);
    }
    return out;
  };
  SECTION("sphere") {
    spec.emitter.shape = EmitterShape::Sphere;
    spec.emitter.radius = 0.5f;
    double meanR3 = 0;
    for (const Particle& p : births(spec)) {
      Vec3f d = p.position - spec.emitter.center;
      REQUIRE(length(d) <= 0.5f + 1e-5f);
      REQUIRE(dot(normalize(p.velocity), d) >= length(d) * 0.9999f);  // outward
      meanR3 += std::pow(length(d) / 0.5, 3) / 4000;
    }
    CHECK(std::abs(meanR3 - 0.5) < 0.03);  // uniform in the ball: r^3 uniform on [0, 1]
  }
  SECTION("circle and rectangle with an ejection cone") {
    for (EmitterShape shape : {EmitterShape::Circle, EmitterShape::Rectangle}) {
      spec.emitter.shape = shape;
      spec.emitter.normal = normalize(Vec3f(0, 1, 1));
      orthonormalBasis(spec.emitter.normal, spec.emitter.u, spec.emitter.v);
      spec.emitter.width = 0.6f;
      spec.emitter.height = 0.2f;
      spec.emitter.ejectionAngle = 25;
      float widest = 0;
      for (const Particle& p : births(spec)) {
        Vec3f d = p.position - spec.emitter.center;
        REQUIRE(std::abs(dot(d, spec.emitter.normal)) < 1e-5f);  // on the plane
        if (shape == EmitterShape::Circle) REQUIRE(length(d) <= 0.5f + 1e-5f);
        if (shape == EmitterShape::Rectangle)
          REQUIRE((std::abs(dot(d, spec.emitter.u)) <= 0.3f + 1e-5f &&
                   std::abs(dot(d, spec.emitter.v)) <= 0.1f + 1e-5f));
        float angle =
            std::acos(std::clamp(dot(normalize(p.velocity), spec.emitter.normal), -1.0f, 1.0f)) * 180 / kPi;
        REQUIRE(angle <= 25.01f);
        widest = std::max(widest, angle);
      }
      CHECK(widest > 24.5f);  // the cone is filled to its edge
      CHECK(widest > 22.0f);  // control: a 22-degree cone would be exceeded
    }
  }
}

TEST_CASE("Particles.Determinism") {
  Spec spec = basicSpec();
  const int f = 17;
  particles::Frame alone = simulate(spec, f, 0);
  REQUIRE(alone.particles.size() > 100);
  for (int g = 0; g < f; ++g) simulate(spec, g, 0);  // a sequence before it changes nothing
  particles::Frame again = simulate(spec, f, 0);
  particles::Frame oneThread;
  tbb::task_arena(1).execute([&] { oneThread = simulate(spec, f, 0); });
  REQUIRE(again.particles.size() == alone.particles.size());
  REQUIRE(oneThread.particles.size() == alone.particles.size());
  for (size_t i = 0; i < alone.particles.size(); ++i) {
    REQUIRE(sameParticle(alone.particles[i], again.particles[i]));
    REQUIRE(sameParticle(alone.particles[i], oneThread.particles[i]));
  }

  // Reeves' loop, frame by frame from 0: generate, remove the dead, move the rest.
  std::vector<Particle> live;
  for (int frame = 0; frame <= f; ++frame) {
    for (Particle& p : live) {
      p.lifetime -= 1;
      p.position += p.velocity;
      p.velocity += spec.gravity + (spec.wind - p.velocity) * spec.drag;
    }
    std::erase_if(live, [](const Particle& p) { return !(p.lifetime > 0); });
    int64_t n = birthCount(spec, frame, 0);
    for (int64_t k = 0; k < n; ++k) {
      Particle p;
      if (particleAt(spec, frame, uint32_t(k), frame, p)) live.push_back(p);
    }
  }
  REQUIRE(live.size() == alone.particles.size());
  for (size_t i = 0; i < live.size(); ++i) {
    const Particle &a = live[i], &b = alone.particles[i];
    REQUIRE((a.birthFrame == b.birthFrame && a.index == b.index));
    REQUIRE(length(a.position - b.position) < 1e-5f);
    REQUIRE(std::abs(a.lifetime - b.lifetime) < 1e-4f);
  }

  Spec other = spec;
  other.seed = 12;
  particles::Frame control = simulate(other, f, 0);
  bool differs = control.particles.size() != alone.particles.size();
  for (size_t i = 0; !differs && i < alone.particles.size(); ++i)
    differs = !sameParticle(control.particles[i], alone.particles[i]);
  CHECK(differs);
}

TEST_CASE("Particles.RasterizationConservesMass") {
  Spec spec = basicSpec();
  spec.births.mean = 3000;
  spec.births.variation = 500;
  particles::Frame frame = simulate(spec, 20, 0);
  REQUIRE(frame.particles.size() > 10000);
  double mass = 0;
  for (const Particle& p : frame.particles) mass += particleMass(p);
  for (float voxel : {0.02f, 0.05f}) {
    VolumeGrids grids = particles::rasterize(frame, voxel, "test");
    double gridMass = particles::gridMass(*grids.density);
    INFO("voxel " << voxel << ": particles " << mass << ", grid " << gridMass);
    CHECK(std::abs(gridMass - mass) < 1e-5 * mass);
    // The emission grid holds mass-weighted luminances: within the particles' range.
    float lo = 1e30f, hi = 0;
    for (const Particle& p : frame.particles)
      lo = std::min(lo, luminance(p.color)), hi = std::max(hi, luminance(p.color));
    for (auto it = grids.emission->cbeginValueOn(); it; ++it)
      if (*it != 0) REQUIRE((*it >= lo * 0.999f && *it <= hi * 1.001f));
    // Control: OpenVDB's weighted average of the same attribute.
    auto average = particles::rasterizeTrilinearAverage(frame, voxel);
    double averageMass = 0;
    for (auto it = average->cbeginValueOn(); it; ++it) averageMass += *it;
    averageMass *= double(voxel) * voxel * voxel;
    CHECK(std::abs(averageMass - mass) > 0.1 * mass);
  }
  particles::Frame empty;
  CHECK(particles::gridMass(*particles::rasterize(empty, 0.1f, "empty").density) == 0);
}

TEST_CASE("Particles.PointsAddTheirFluxWithDepthTest") {
  const int w = 64, h = 48;
  auto camera =
      test::build<Camera>(TypeCategory::Camera, test::json(R"({"type": "perspective", "position": [0, 0, 5],
                                                   "look_at": [0, 0, 0], "fov": 40})"));
  camera->setResolution(w, h);
  auto streaking =
      test::build<Camera>(TypeCategory::Camera, test::json(R"({"type": "perspective", "position": [0, 0, 5],
                                                      "look_at": [0, 0, 0], "fov": 40, "shutter": [-0.5, 0.5]})"));
  streaking->setResolution(w, h);
  particles::Frame frame;
  Particle p;
  p.position = Vec3f(0.1f, -0.05f, 0);
  p.velocity = Vec3f(0.3f, 0.1f, 0);
  p.color = Color(2, 1, 0.5f);
  p.transparency = 0.25f;
  p.size = 0.04f;
  p.lifetime = 1;
  frame.particles.push_back(p);
  Vec2f film;
  float perUnit;
  REQUIRE(camera->project(p.position, film, perUnit));
  const float r = p.size * perUnit;
  const Color flux = p.color * (0.75f * kPi * r * r);

  // An image of `wallDepth` everywhere (coverage 1), or none (0).
  auto render = [&](const Camera& cam, float wallDepth, const particles::Frame& fr) {
    Film image(w, h, false);
    if (wallDepth > 0)
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          CameraSample s;
          s.alpha = 1;
          s.depth = wallDepth;
          image.add(x, y, s);
        }
    const int window[4] = {0, 0, w, h};
    FilmLayer layer(image, 1, window);
    splatParticles(fr, cam, 1, layer);
    ImageChannels out = image.resolve(1, {});
    Color sum(0.f);
    for (int i = 0; i < w * h; ++i)
      sum += Color(out.pixels[4 * i], out.pixels[4 * i + 1], out.pixels[4 * i + 2]);
    return sum;
  };
  auto near = [](const Color& a, const Color& b) { return length(a - b) < 1e-4f * length(b); };
  CHECK(near(render(*camera, 0, frame), flux));     // nothing in the image: all of it
  CHECK(near(render(*camera, 6, frame), flux));     // a wall behind the particle (depth 5)
  CHECK(isBlack(render(*camera, 4, frame)));        // a wall in front
  CHECK(near(render(*streaking, 0, frame), flux));  // a streak carries the same light
  particles::Frame bigger = frame;
  bigger.particles[0].size *= 1.1f;
  CHECK_FALSE(near(render(*camera, 0, bigger), flux));  // control

  // A silhouette pixel, half covered by a surface in front: half the light passes.
  Film image(w, h, false);
  const int window[4] = {0, 0, w, h};
  CameraSample s;
  s.alpha = 1;
  s.depth = 4;
  image.add(3, 4, s);
  image.add(3, 4, CameraSample{});
  FilmLayer layer(image, 2, window);
  CHECK(layer.coverage(3, 4) == 0.5f);
  CHECK(layer.surfaceDepth(3, 4) == 4);
  CHECK(layer.visibility(3, 4, 5) == 0.5f);
  CHECK(layer.visibility(3, 4, 3) == 1);
  CHECK(layer.visibility(5, 5, 1e6f) == 1);
  layer.add(0, 0, Color(std::nanf(""), 0, 0));
  CHECK(layer.nonFinite() == 1);
}

TEST_CASE("Particles.BadInputNamesFileAndPath") {
  auto load = [](const std::string& fire) {
    std::string text = R"({"media": {"fire": )" + fire + "}}";
    try {
      test::scene(text.c_str());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  const std::string base = R"("type": "particles", "emitter": {"shape": "circle", "radius": 0.1},
                              "birth": {"mean": 10}, "lifetime": 5)";
  CHECK(load("{" + base + "}") == "(no error)");
  CHECK(load(R"({"type": "particles", "birth": {"mean": 10}, "lifetime": 5})")
            .starts_with("test: media.fire.emitter: expected the generation shape"));
  CHECK(load(R"({"type": "particles", "emitter": {"shape": "cube"}, "birth": {"mean": 10}, "lifetime": 5})")
            .starts_with("test: media.fire.emitter.shape: "));
  CHECK(load("{" + base + R"(, "speed": {"mean": 1, "varation": 2}})")
            .starts_with("test: media.fire.speed.varation: "));
  CHECK(load(R"({"type": "particles", "emitter": {"radius": 0.1}, "birth": {"mean": 10, "frames": [5, 2]},
                 "lifetime": 5})")
            .starts_with("test: media.fire.birth.frames: expected [first, last]"));
  CHECK(load("{" + base + R"(, "scale": 5})")
            .starts_with("test: media.fire.scale: "));  // a grid key, points rendering
  CHECK(load("{" + base + R"(, "rendering": "splats"})").starts_with("test: media.fire.rendering: "));
  CHECK(load(R"({"type": "particles", "emitter": {"radius": 0.1}, "birth": {"mean": 1e10}, "lifetime": 5})")
            .starts_with("test: media.fire.birth: "));
  CHECK(load("{" + base + "}").find('\n') == std::string::npos);
  // camera.shutter
  CHECK_THROWS_WITH(test::scene(R"({"camera": {"type": "perspective", "shutter": [0.5, 0]}})"),
                    Catch::StartsWith("test: camera.shutter: expected [open, close]"));
}
