// Writes the procedural OpenVDB grids of lancer's volume scenes (built as the tool
// lancer_make_volume_grids):
//
//   lancer_make_volume_grids OUT_DIR                 cloud.vdb (64^3) and plume.vdb (64 x 96 x 64)
//   lancer_make_volume_grids OUT_DIR --cloud N       cloud.vdb only, N^3 voxels (the benchmarks' 256^3)
//
// cloud.vdb, grid "density": a cumulus-like ball, an ellipsoid squashed along y whose
// edge is displaced by fractional Brownian motion (core/textures/noise.h):
//   d(p) = clamp((1 - |p / (1, 0.62, 1)| + 0.4 fbm(1.9 p + o, 5 octaves, gain 0.45)) / 0.06, 0, 1)
// over [-1, 1]^3 (scene units), voxel 2/N.
// plume.vdb, grids "density" and "temperature": a smoke plume rising from a burner at the
// origin, radius r(y) = 0.08 + 0.22 y over y in [0, 1.5], its axis wandering by noise:
//   density      d = (1 - (dist / r)^2)_+ (0.6 + 0.4 fbm) min(1, y / 0.08) (1 - y / 1.5)
//   temperature  T = 1900 K * exp(-y / 0.25) (1 - (dist / r)^2)_+  (fire at the base, kelvin)
// The grids are deterministic (the noise has a fixed permutation); values below 1e-4
// stay inactive background (0), so the files are sparse. Floats are saved as half.
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/textures/noise.h"

using lancer::Vec3f;

namespace {

float clamp01(float x) {
  return std::min(std::max(x, 0.f), 1.f);
}

openvdb::FloatGrid::Ptr makeGrid(const std::string& name, double voxel, const openvdb::Vec3d& origin) {
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setName(name);
  // Index (i, j, k) is the voxel centred at origin + voxel (i, j, k).
  auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  transform->postTranslate(origin);
  grid->setTransform(transform);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  grid->setSaveFloatAsHalf(true);
  return grid;
}

openvdb::FloatGrid::Ptr cloud(int n) {
  const double voxel = 2.0 / n;
  auto grid = makeGrid("density", voxel, openvdb::Vec3d(-1 + 0.5 * voxel));
  auto accessor = grid->getAccessor();
  const Vec3f offset(17.3f, 4.1f, 9.7f);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3f p(float(-1 + (i + 0.5) * voxel), float(-1 + (j + 0.5) * voxel), float(-1 + (k + 0.5) * voxel));
        Vec3f q(p.x, p.y / 0.62f, p.z);
        float shape = 1 - std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
        if (shape < -0.8f) continue;  // beyond the noise's reach (|0.4 fbm| < 0.4 * 1.8)
        float d = clamp01((shape + 0.4f * lancer::noise::fbm(p * 1.9f + offset, 5, 2.0f, 0.45f)) / 0.06f);
        if (d > 1e-4f) accessor.setValue(openvdb::Coord(i, j, k), d);
      }
  grid->pruneGrid();
  return grid;
}

void plume(openvdb::FloatGrid::Ptr& density, openvdb::FloatGrid::Ptr& temperature) {
  const int nx = 64, ny = 96, nz = 64;
  const double voxel = 1.5 / ny, half = nx * voxel / 2;
  openvdb::Vec3d origin(-half + 0.5 * voxel, 0.5 * voxel, -half + 0.5 * voxel);
  density = makeGrid("density", voxel, origin);
  temperature = makeGrid("temperature", voxel, origin);
  auto d = density->getAccessor();
  auto t = temperature->getAccessor();
  for (int j = 0; j < ny; ++j) {
    float y = float((j + 0.5) * voxel);
    float radius = 0.08f + 0.22f * y;
    // The axis wanders with height, as a plume does in still air.
    float ax = 0.25f * y * lancer::noise::perlin(Vec3f(0.5f, y * 1.7f, 3.1f));
    float az = 0.25f * y * lancer::noise::perlin(Vec3f(7.2f, y * 1.7f, 0.4f));
    for (int k = 0; k < nz; ++k)
      for (int i = 0; i < nx; ++i) {
        float x = float(origin.x() + i * voxel), z = float(origin.z() + k * voxel);
        float dx = x - ax, dz = z - az;
        float falloff = 1 - (dx * dx + dz * dz) / (radius * radius);
        if (!(falloff > 0)) continue;
        Vec3f p(x, y, z);
        float swirl =
            0.6f + 0.4f * lancer::noise::fbm(p * 6.0f + Vec3f(3.3f, -2.0f * y, 1.1f), 4, 2.0f, 0.5f);
        float value = falloff * swirl * std::min(1.f, y / 0.08f) * (1 - y / 1.5f);
        if (value > 1e-4f) d.setValue(openvdb::Coord(i, j, k), value);
        float kelvin = 1900.f * std::exp(-y / 0.25f) * falloff;
        if (kelvin > 1.f) t.setValue(openvdb::Coord(i, j, k), kelvin);
      }
  }
  density->pruneGrid();
  temperature->pruneGrid();
}

void write(const std::string& path, const openvdb::GridPtrVec& grids) {
  openvdb::io::File file(path);
  file.write(grids);
  file.close();
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--cloud")) {
    std::fprintf(stderr, "usage: %s OUT_DIR [--cloud N]\n", argv[0]);
    return 2;
  }
  openvdb::initialize();
  const std::string dir = argv[1];
  int n = argc == 4 ? std::atoi(argv[3]) : 64;
  if (n < 4 || n > 1024) {
    std::fprintf(stderr, "error: --cloud takes 4 to 1024 voxels, not %s\n", argv[3]);
    return 2;
  }
  write(dir + "/cloud.vdb", {cloud(n)});
  if (argc == 4) return 0;
  openvdb::FloatGrid::Ptr density, temperature;
  plume(density, temperature);
  write(dir + "/plume.vdb", {density, temperature});
  return 0;
}
