// The volumes plugin's grid medium (plugins/volumes, linked here as lancer_volumes):
//
//   - VdbMedium.SlabTransmittanceIsBeerLambert: a slab of 20 voxels of density 1 (its
//     trilinear ramps at the faces add half a voxel each: 20 voxels of optical length) has
//     T = exp(-sigma_t d), by residual ratio tracking, plain ratio tracking and ray
//     marching, through and from inside. Control: exp(-sigma_t (d + 1 voxel)) is rejected.
//   - MajorantGrid.BoundsTheTrilinearDensity: random grids (negative values, inactive
//     values, tiles), cell sizes 1-5, random rays: everywhere along the ray the density is
//     within [control, majorant] of the segment holding it, and 0 between segments.
//     Control: the cells' maxima without the one-voxel dilation are exceeded somewhere.
//   - VdbMedium.TrackingIsUnbiased: in a smooth heterogeneous grid, ratio and residual
//     ratio tracking, and the scattering probability of delta tracking (1 - T for a white
//     medium), agree with ray marching at a tiny step (0.01 voxel) within 4 standard
//     errors. Control: a 10% denser reference is rejected.
//   - VdbMedium.MissesAndEmptyGridsCostNoLookup: counted density lookups: none for rays that
//     miss or end before the box, nor for an empty grid and a semi-infinite ray, nor for
//     residual ratio tracking where its control is exact; plain ratio tracking there does.
//   - VdbMedium.AutoMajorantPicksByTheCells: a solid block takes one global majorant, one
//     dense voxel in a faint box the grid (control: "grid" and "global" given explicitly).
//   - VdbMedium.DenseGridsStayFinite: density 1e8: T = 0, flights end at the entry.
//   - Blackbody.*: Planck's law integrates to sigma T^4 / pi; the colours' chromaticities
//     lie on the Planckian locus (published CIE 1931 values) within 0.005 (the
//     Gaussian fit of the colour-matching functions is off by 0.0044 at 1500 K).
//   - VdbFile.*: the one-line messages of bad files and grids.
//   - VolumeGrids.CommittedGridsMatchTheGenerator: scenes/data/*.vdb are the tool's output.
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/media/tracking.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "plugins/volumes/blackbody.h"
#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/majorant_grid.h"
#include "plugins/volumes/vdb_file.h"
#include "plugins/volumes/vdb_structure.h"

using namespace lancer;

namespace {

openvdb::FloatGrid::Ptr makeGrid(double voxel) {
  initializeOpenVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setName("density");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
  return grid;
}

std::unique_ptr<Medium> mediumOf(openvdb::FloatGrid::Ptr grid, const Json& keys) {
  Params params(keys, "test.json", "media.m");
  BuildContext context("test.json", ".");
  VolumeGrids grids;
  grids.density = grid;
  grids.source = "test";
  auto medium = makeGridMedium(grids, readGridMediumOptions(params), params, context);
  params.finish();
  return medium;
}

struct Estimate {
  double mean = 0, stderror = 0;
};

template <typename F>
Estimate average(int n, F&& sample) {
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    double v = sample(i);
    sum += v;
    sum2 += v * v;
  }
  double mean = sum / n;
  return {mean, std::sqrt(std::max(sum2 / n - mean * mean, 0.0) / n)};
}

Estimate meanTransmittance(const Medium& m, Vec3f o, Vec3f d, float tMax, int n) {
  return average(n, [&](int i) {
    SampleStream s(7, uint64_t(i), 0);
    return double(transmittance(m, o, d, tMax, s).x);
  });
}

}  // namespace

TEST_CASE("VdbMedium.SlabTransmittanceIsBeerLambert") {
  auto grid = makeGrid(0.1);
  grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(19)), 1.f, true);
  const double sigmaT = 0.5;  // scale 1, sigma_a 0.3 + sigma_s 0.2
  // Along x through voxel centres y = z = 9.5 voxels: index -1 .. 20 crossed.
  const Vec3f origin(-1.f, 0.95f, 0.95f), dir(1, 0, 0);
  const double through = std::exp(-sigmaT * 2.0), inside = std::exp(-sigmaT * 1.0);
  const double control = std::exp(-sigmaT * 2.1);
  for (const char* tracking : {"residual_ratio", "ratio"}) {
    INFO(tracking);
    auto m = mediumOf(
        grid, Json{{"sigma_a", 0.3}, {"sigma_s", 0.2}, {"shadow_tracking", tracking}, {"majorant", "grid"}});
    Estimate all = meanTransmittance(*m, origin, dir, 1e30f, 40000);
    CHECK(std::abs(all.mean - through) < 4 * all.stderror + 1e-5);
    CHECK(std::abs(all.mean - control) > 4 * all.stderror + 1e-5);
    // From x = 0.5 to 1.5 (voxels 5 to 15), all inside the plateau.
    Estimate part = meanTransmittance(*m, Vec3f(0.5f, 0.95f, 0.95f), dir, 1.0f, 4000);
    CHECK(std::abs(part.mean - inside) < 4 * part.stderror + 1e-5);
  }
  // The medium's transform after the grid's map: scaled by 2, turned 90 degrees about z (x
  // to y), moved. The slab's x is now world y, twice as long: T = exp(-sigma_t 4).
  {
    Json placed{{"sigma_a", 0.3},
                {"sigma_s", 0.2},
                {"transform", Json::array({Json{{"scale", 2}}, Json{{"rotate", {0, 0, 1, 90}}},
                                           Json{{"translate", {1, 2, 3}}}})}};
    auto m = mediumOf(grid, placed);
    // Index (i, 9.5, 9.5) -> grid (0.1 i, 0.95, 0.95) -> scaled (0.2 i, 1.9, 1.9) -> turned
    // (-1.9, 0.2 i, 1.9) -> moved (-0.9, 2 + 0.2 i, 4.9).
    Estimate t = meanTransmittance(*m, Vec3f(-0.9f, 0.f, 4.9f), Vec3f(0, 1, 0), 1e30f, 40000);
    CHECK(std::abs(t.mean - std::exp(-sigmaT * 4.0)) < 4 * t.stderror + 1e-5);
    CHECK(std::abs(t.mean - std::exp(-sigmaT * 2.0)) > 4 * t.stderror + 1e-5);  // control: unscaled
  }
  auto marched =
      mediumOf(grid, Json{{"sigma_a", 0.3}, {"sigma_s", 0.2}, {"integration", "ray_march"}, {"step", 0.5}});
  SampleStream s(1, 0, 0);
  CHECK(transmittance(*marched, origin, dir, 1e30f, s).x == Approx(through).epsilon(1e-4));
  CHECK(transmittance(*marched, Vec3f(0.5f, 0.95f, 0.95f), dir, 1.0f, s).x == Approx(inside).epsilon(1e-4));
}

TEST_CASE("MajorantGrid.BoundsTheTrilinearDensity") {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  int undilatedViolations = 0, checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    auto grid = makeGrid(1.0);
    auto acc = grid->getAccessor();
    for (int n = 0; n < 300; ++n) {
      openvdb::Coord c{int(u(rng) * 12), int(u(rng) * 12), int(u(rng) * 12)};
      float v = float(u(rng) * 2 - 0.3);  // some negative: clamped at 0
      acc.setValue(c, v);
      if (u(rng) < 0.2) acc.setValueOff(c);  // inactive but non-zero: samplers still read it
    }
    if (trial % 4 == 0) grid->tree().addTile(1, openvdb::Coord(16, 0, 0), 0.7f, true);  // an 8^3 tile
    int cell = 1 + trial % 5;
    MajorantGrid majorants(*grid, cell, true);
    auto sampler = grid->getConstAccessor();
    auto density = [&](const openvdb::Vec3d& q) {
      return std::max(openvdb::tools::BoxSampler::sample(sampler, q), 0.f);
    };
    for (int r = 0; r < 200; ++r) {
      openvdb::Vec3d o{u(rng) * 40 - 10, u(rng) * 40 - 10, u(rng) * 40 - 10};
      openvdb::Vec3d target{u(rng) * 26 - 1, u(rng) * 14 - 1, u(rng) * 14 - 1};
      openvdb::Vec3d d = (target - o);
      d.normalize();
      if (r % 7 == 0) d = openvdb::Vec3d(1, 0, 0);  // axis-aligned rays
      double t0, t1;
      if (!majorants.clip(o, d, 1e30, t0, t1)) continue;
      std::vector<std::array<double, 4>> segments;
      majorants.walk(o, d, t0, t1, [&](double a, double b, float mx, float mn) {
        segments.push_back({a, b, mx, mn});
        return true;
      });
      for (int k = 0; k < 300; ++k) {
        // Around the clipped range too (t >= 0: the ray starts at its origin).
        double t = std::max(0.0, t0 - 1) + (t1 + 1 - std::max(0.0, t0 - 1)) * u(rng);
        openvdb::Vec3d q = o + d * t;
        float value = density(q);
        const std::array<double, 4>* in = nullptr;
        for (const auto& s : segments)
          if (t >= s[0] && t <= s[1]) in = &s;
        ++checked;
        if (!in) {
          REQUIRE(value == 0.f);
          continue;
        }
        REQUIRE(value <= (*in)[2] * (1 + 1e-6) + 1e-7);
        REQUIRE(value >= (*in)[3] * (1 - 1e-6) - 1e-7);
        // The control: the maximum over the cell's own voxels, not dilated.
        openvdb::Vec3d c = (q - majorants.boxMin()) / cell;
        openvdb::Coord lo = openvdb::Coord::floor(majorants.boxMin()) +
                            openvdb::Coord(int(std::floor(c.x())) * cell, int(std::floor(c.y())) * cell,
                                           int(std::floor(c.z())) * cell);
        float own = 0;
        for (int z = 0; z < cell; ++z)
          for (int y = 0; y < cell; ++y)
            for (int x = 0; x < cell; ++x)
              own = std::max(own, sampler.getValue(lo + openvdb::Coord(x, y, z)));
        if (value > own * (1 + 1e-6) + 1e-7) ++undilatedViolations;
      }
    }
  }
  CHECK(checked > 100000);
  CHECK(undilatedViolations > 100);
}

TEST_CASE("VdbMedium.TrackingIsUnbiased") {
  auto grid = makeGrid(0.05);
  auto acc = grid->getAccessor();
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 24; ++j)
      for (int i = 0; i < 24; ++i)
        acc.setValue(openvdb::Coord(i, j, k),
                     float(0.5 + 0.45 * std::sin(0.7 * i) * std::cos(0.4 * j + 0.3 * k)));
  const Vec3f o(-0.2f, 0.31f, 0.52f);
  const Vec3f d = normalize(Vec3f(1.f, 0.35f, 0.12f));
  Json base{{"sigma_a", 0.0}, {"sigma_s", 1.5}, {"majorant", "grid"}};
  Json fine = base;
  fine["integration"] = "ray_march";
  fine["step"] = 0.01;
  SampleStream s0(1, 0, 0);
  const double reference = transmittance(*mediumOf(grid, fine), o, d, 1e30f, s0).x;
  Json denser = fine;
  denser["scale"] = 1.1;
  const double control = transmittance(*mediumOf(grid, denser), o, d, 1e30f, s0).x;
  REQUIRE(reference > 0.2);
  REQUIRE(reference < 0.8);
  for (const char* tracking : {"residual_ratio", "ratio"}) {
    INFO(tracking);
    Json keys = base;
    keys["shadow_tracking"] = tracking;
    auto m = mediumOf(grid, keys);
    Estimate t = meanTransmittance(*m, o, d, 1e30f, 20000);
    CHECK(std::abs(t.mean - reference) < 4 * t.stderror);
    CHECK(std::abs(t.mean - control) > 4 * t.stderror);
  }
  // Delta tracking: a white medium scatters with probability 1 - T.
  auto m = mediumOf(grid, base);
  Estimate scattered = average(20000, [&](int i) {
    SampleStream s(3, uint64_t(i), 0);
    Color beta(1.f), radiance(0.f);
    MediumScattering ms;
    bool hit = sampleFreeFlight(*m, o, d, 1e30f, s, beta, radiance, ms);
    return hit ? double(beta.x) : 0.0;
  });
  CHECK(std::abs(scattered.mean - (1 - reference)) < 4 * scattered.stderror);
  CHECK(std::abs(scattered.mean - (1 - control)) > 4 * scattered.stderror);
}

TEST_CASE("VdbMedium.MissesAndEmptyGridsCostNoLookup") {
  auto grid = makeGrid(0.1);
  grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(9)), 1.f, true);
  auto m = mediumOf(grid, Json{{"sigma_s", 1.0}});
  SampleStream s(1, 0, 0);
  uint64_t before = densityLookupsOnThisThread();
  // Passes beside the box (voxels 0-9 of 0.1, dilated by one: -0.1 .. 1.0).
  CHECK(transmittance(*m, Vec3f(-5, 1.01f, 0.5f), Vec3f(1, 0, 0), 1e30f, s).x == 1.f);
  CHECK(transmittance(*m, Vec3f(-5, 1.5f, 0.5f), Vec3f(1, 0, 0), 1e30f, s).x == 1.f);
  Color beta(1.f), radiance(0.f);
  MediumScattering ms;
  CHECK_FALSE(sampleFreeFlight(*m, Vec3f(0.5f, 0.5f, -5), Vec3f(0, 1, 0), 1e30f, s, beta, radiance, ms));
  // Ends before the box.
  CHECK(transmittance(*m, Vec3f(-5, 0.5f, 0.5f), Vec3f(1, 0, 0), 4.5f, s).x == 1.f);
  CHECK(densityLookupsOnThisThread() == before);
  // Rays inside a cube's plateau (x from voxel 8 to 22 of 0-31 at y = z = 11: cells of 8 whose dilations
  // stay inside it) cost residual ratio tracking no lookup, its control being exact there;
  // plain ratio tracking looks up (the control of the count).
  auto wide = makeGrid(0.1);
  wide->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31)), 1.f, true);
  auto residual = mediumOf(wide, Json{{"sigma_s", 1.0}, {"majorant", "grid"}});
  auto ratio = mediumOf(wide, Json{{"sigma_s", 1.0}, {"shadow_tracking", "ratio"}, {"majorant", "grid"}});
  uint64_t residualLookups = 0, ratioLookups = 0;
  for (int i = 0; i < 100; ++i) {
    uint64_t a = densityLookupsOnThisThread();
    CHECK(transmittance(*residual, Vec3f(0.8f, 1.1f, 1.1f), Vec3f(1, 0, 0), 1.4f, s).x ==
          Approx(std::exp(-1.4)).epsilon(1e-5));
    uint64_t b = densityLookupsOnThisThread();
    transmittance(*ratio, Vec3f(0.8f, 1.1f, 1.1f), Vec3f(1, 0, 0), 1.4f, s);
    residualLookups += b - a;
    ratioLookups += densityLookupsOnThisThread() - b;
  }
  CHECK(residualLookups == 0);
  CHECK(ratioLookups > 50);

  // An empty grid with a semi-infinite ray: no lookup, no loop.
  auto empty = mediumOf(makeGrid(0.1), Json{{"sigma_s", 1.0}});
  uint64_t start = densityLookupsOnThisThread();
  CHECK(transmittance(*empty, Vec3f(0, 0, 0), Vec3f(0, 0, 1), std::numeric_limits<float>::infinity(), s).x ==
        1.f);
  CHECK(densityLookupsOnThisThread() == start);
}

TEST_CASE("VdbMedium.DenseGridsStayFinite") {
  auto grid = makeGrid(0.1);
  grid->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(9)), 1.f, true);
  for (const char* tracking : {"residual_ratio", "ratio"}) {
    auto m = mediumOf(
        grid, Json{{"sigma_a", 0.5}, {"sigma_s", 0.5}, {"scale", 1e8}, {"shadow_tracking", tracking}});
    for (int i = 0; i < 100; ++i) {
      SampleStream s(5, uint64_t(i), 0);
      Color t = transmittance(*m, Vec3f(-1, 0.45f, 0.45f), Vec3f(1, 0, 0), 1e30f, s);
      REQUIRE(std::isfinite(t.x));
      REQUIRE(t.x == 0.f);
      Color beta(1.f), radiance(0.f);
      MediumScattering ms;
      if (sampleFreeFlight(*m, Vec3f(-1, 0.45f, 0.45f), Vec3f(1, 0, 0), 1e30f, s, beta, radiance, ms)) {
        REQUIRE(std::isfinite(beta.x));
        REQUIRE(ms.p.x < -0.09f);  // within the first 1e-6 of the entry at -0.1
      }
    }
  }
}

TEST_CASE("Blackbody.PlanckIntegratesToStefanBoltzmann") {
  const double sigmaSB = 5.670374419e-8;
  for (double kelvin : {1000.0, 3000.0, 6500.0}) {
    // int_0^inf B dlambda = sigma T^4 / pi, on a log-spaced grid from 50 nm to 1 mm.
    double sum = 0;
    const int n = 20000;
    const double a = std::log(50e-9), b = std::log(1e-3);
    for (int i = 0; i < n; ++i) {
      double l = std::exp(a + (b - a) * (i + 0.5) / n);
      sum += planckRadiance(l, kelvin) * l * (b - a) / n;
    }
    CHECK(sum == Approx(sigmaSB * std::pow(kelvin, 4) / M_PI).epsilon(1e-4));
  }
}

TEST_CASE("Blackbody.ColoursLieOnThePlanckianLocus") {
  // CIE 1931 (x, y) of the Planckian locus (Wyszecki and Stiles).
  struct Point {
    double kelvin, x, y;
  };
  for (Point p : {Point{1500, 0.5857, 0.3931}, Point{2000, 0.5267, 0.4133}, Point{3000, 0.4369, 0.4041},
                  Point{5000, 0.3451, 0.3516}, Point{6500, 0.3135, 0.3236}, Point{10000, 0.2807, 0.2884}}) {
    INFO(p.kelvin);
    Vec3d c = blackbodyXYZ(p.kelvin);
    double x = c.x / (c.x + c.y + c.z), y = c.y / (c.x + c.y + c.z);
    CHECK(std::abs(x - p.x) < 0.005);
    CHECK(std::abs(y - p.y) < 0.005);
    Vec3d hotter = blackbodyXYZ(p.kelvin * 1.25);  // control
    CHECK(std::abs(hotter.x / (hotter.x + hotter.y + hotter.z) - p.x) > 0.005);
  }
  // The scale: luminance 1 at 1500 K, and the white point near 6500 K.
  Color at1500 = blackbodyRadiance(1500);
  CHECK(0.2126 * at1500.x + 0.7152 * at1500.y + 0.0722 * at1500.z == Approx(1).epsilon(0.02));
  Color white = blackbodyRadiance(6500);
  CHECK(white.x / white.z == Approx(1).epsilon(0.05));
  CHECK(blackbodyRadiance(400).x == 0.f);
  CHECK(blackbodyRadiance(std::nanf("")).x == 0.f);
}

namespace {

// The bytes of a file as io::File writes it (with grid offsets, as Houdini, Blender and
// pyopenvdb write them).
std::string vdbBytes(const openvdb::GridPtrVec& grids) {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("lancer_test_" + std::to_string(getpid()) + ".vdb");
  openvdb::io::File(path.string()).write(grids);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return bytes;
}

// The bytes of an io::Stream: no grid offsets.
std::string vdbStreamBytes(const openvdb::GridPtrVec& grids) {
  std::ostringstream out(std::ios_base::binary);
  openvdb::io::Stream(out).write(grids);
  return out.str();
}

std::string errorOf(const std::string& bytes, const std::string& grid) {
  try {
    readVdbGrids(bytes, "t.vdb", {{grid, "density_grid"}});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("VdbFile.ReadsGridsAndRefusesBadOnes") {
  auto density = makeGrid(0.1);
  density->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
  auto temperature = makeGrid(0.1);
  temperature->setName("temperature");
  auto vector = openvdb::Vec3SGrid::create();
  vector->setName("velocity");
  std::string bytes = vdbBytes({density, temperature, vector});
  auto grids =
      readVdbGrids(bytes, "t.vdb", {{"density", "density_grid"}, {"temperature", "temperature_grid"}});
  REQUIRE(grids.size() == 2);
  CHECK(grids[0]->tree().getValue(openvdb::Coord(1, 2, 3)) == 0.5f);

  CHECK(errorOf(bytes, "dens") ==
        "t.vdb: no grid 'dens' (the file has: 'density', 'temperature', 'velocity')");
  CHECK(errorOf(bytes, "velocity") == "t.vdb: grid 'velocity' is of type 'vec3s', expected float");
  CHECK(errorOf("not a vdb file", "density") == "t.vdb: not an OpenVDB file (no 'VDB' magic number)");
  // A stream (io::Stream: no offsets) reads too, as far as the walk can follow it: a grid
  // it does not walk (not float) hides those after it (vdb_structure.h).
  std::string stream = vdbStreamBytes({density, temperature, vector});
  auto fromStream = readVdbGrids(stream, "t.vdb", {{"temperature", "t"}, {"density", "density_grid"}});
  CHECK(fromStream[1]->tree().getValue(openvdb::Coord(1, 2, 3)) == 0.5f);
  CHECK(errorOf(stream, "velocity") == "t.vdb: grid 'velocity' is of type 'vec3s', expected float");
  CHECK(
      errorOf(vdbStreamBytes({vector, density}), "density") ==
      "t.vdb: no grid 'density' (the file has: 'velocity'; in this stream without grid offsets, those after "
      "'velocity' are unknown to lancer)");
  // OpenVDB reads only the float grids asked for; a grid lancer does not read is not
  // looked into (the velocity grid's last 8 bytes, its root's tile and child counts, made
  // 0xff). Control: the same in the temperature grid, which the walk follows, is refused.
  VdbLayout layout = walkVdbStructure(bytes);
  REQUIRE(layout.problem.empty());
  REQUIRE(layout.grids.size() == 3);
  REQUIRE(layout.grids[2].name == "velocity");
  auto spoilTail = [&](const VdbLayout::Grid& grid) {
    std::string spoilt = bytes;
    std::fill(spoilt.begin() + long(grid.end - 8), spoilt.begin() + long(grid.end), char(0xff));
    return spoilt;
  };
  CHECK(readVdbGrids(spoilTail(layout.grids[2]), "t.vdb", {{"density", "density_grid"}})[0]->tree().getValue(
            openvdb::Coord(1, 2, 3)) == 0.5f);
  CHECK(errorOf(spoilTail(layout.grids[1]), "density")
            .rfind("t.vdb: the OpenVDB file is truncated or corrupt: grid 'temperature'", 0) == 0);
  // OpenVDB reads on past a truncated file's end; lancer's stream hands it zeros there and
  // says so, wherever the cut (the same message every run, valgrind-clean). A cut that the
  // structure walk sees (vdb_structure.h: the header, a length past the end) says where.
  CHECK(errorOf(bytes.substr(0, 9), "density") ==
        "t.vdb: the OpenVDB file is truncated or corrupt: the header: the file ends inside it");
  for (size_t cut : {size_t(100), bytes.size() / 2, bytes.size() - 1}) {
    std::string message = errorOf(bytes.substr(0, cut), "density");
    CHECK(message.rfind("t.vdb: the OpenVDB file is truncated", 0) == 0);
    CHECK(errorOf(bytes.substr(0, cut), "density") == message);
  }

  auto stretched = makeGrid(0.1);
  stretched->setTransform(openvdb::math::Transform::createLinearTransform(
      openvdb::math::Mat4d(0.1, 0., 0., 0., 0., 0.1, 0., 0., 0., 0., 0.2, 0., 0., 0., 0., 1.)));
  stretched->tree().setValue(openvdb::Coord(0), 1.f);
  CHECK(errorOf(vdbBytes({stretched}), "density") ==
        "t.vdb: grid 'density': voxels are not cubic (0.1 x 0.1 x 0.2); lancer renders uniform "
        "voxels "
        "only");
  auto infinite = makeGrid(0.1);
  infinite->tree().setValue(openvdb::Coord(4, 5, 6), std::numeric_limits<float>::infinity());
  CHECK(errorOf(vdbBytes({infinite}), "density") ==
        "t.vdb: grid 'density': non-finite value at voxel (4, 5, 6)");
  // Inactive values too (samplers read them).
  auto hidden = makeGrid(0.1);
  hidden->tree().setValueOff(openvdb::Coord(1, 1, 1), std::nanf(""));
  hidden->tree().setValue(openvdb::Coord(2, 1, 1), 1.f);
  CHECK(errorOf(vdbBytes({hidden}), "density") ==
        "t.vdb: grid 'density': non-finite value at voxel (1, 1, 1)");
}

TEST_CASE("VdbMedium.RefusesABackgroundOtherThanZero") {
  auto grid = openvdb::FloatGrid::create(0.5f);
  grid->setName("density");
  try {
    mediumOf(grid, Json::object());
    FAIL("accepted");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "test.json: media.m: density grid 'density' has background 0.500000; lancer's media are empty "
          "outside "
          "their grids (background 0)");
  }
}

namespace {

openvdb::FloatGrid::Ptr gridFromFile(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return readVdbGrids(bytes, path, {{name, "grid"}}).at(0);
}

}  // namespace

// scenes/data's committed grids are what scenes/data/make_volume_grids.cpp writes: the
// tool is run into a temporary folder and every grid compared voxel for voxel (both are
// half floats). Control: the cloud of another resolution differs.
TEST_CASE("VolumeGrids.CommittedGridsMatchTheGenerator") {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / ("lancer-grids-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string tool = std::string(LANCER_BINARY_DIR) + "/bin/lancer_make_volume_grids";
  REQUIRE(std::system((tool + " " + dir.string() + " > /dev/null").c_str()) == 0);
  auto same = [](const openvdb::FloatGrid& a, const openvdb::FloatGrid& b) {
    if (a.activeVoxelCount() != b.activeVoxelCount()) return false;
    if (a.transform() != b.transform()) return false;
    auto other = b.getConstAccessor();
    for (auto it = a.cbeginValueOn(); it; ++it)
      if (other.getValue(it.getCoord()) != *it) return false;
    return true;
  };
  const std::string data = std::string(LANCER_SOURCE_DIR) + "/scenes/data/";
  for (auto [file, grid] :
       {std::pair{"cloud.vdb", "density"}, {"plume.vdb", "density"}, {"plume.vdb", "temperature"}}) {
    INFO(file << " " << grid);
    CHECK(same(*gridFromFile(data + file, grid), *gridFromFile((dir / file).string(), grid)));
  }
  REQUIRE(std::system((tool + " " + dir.string() + " --cloud 48 > /dev/null").c_str()) == 0);
  CHECK_FALSE(same(*gridFromFile(data + "cloud.vdb", "density"),
                   *gridFromFile((dir / "cloud.vdb").string(), "density")));
  fs::remove_all(dir);
}

TEST_CASE("VdbMedium.AutoMajorantPicksByTheCells") {
  auto block = makeGrid(0.1);
  block->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31)), 1.f, true);
  auto sparse = makeGrid(0.1);
  sparse->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31)), 0.01f, true);
  sparse->tree().setValue(openvdb::Coord(16), 5.f);
  auto segments = [](const Medium& m) {
    int n = 0;
    forEachMajorant(m, Vec3f(-1, 1.65f, 1.65f), Vec3f(1, 0, 0), 1e30f, [&](const MajorantSegment&) {
      ++n;
      return true;
    });
    return n;
  };
  CHECK(segments(*mediumOf(block, Json::object())) == 1);
  CHECK(mediumOf(block, Json::object())->describe().find("one global majorant") != std::string::npos);
  CHECK(segments(*mediumOf(sparse, Json::object())) > 1);
  // Control: the explicit choices override auto either way.
  CHECK(segments(*mediumOf(block, Json{{"majorant", "grid"}})) > 1);
  CHECK(segments(*mediumOf(sparse, Json{{"majorant", "global"}})) == 1);
}
