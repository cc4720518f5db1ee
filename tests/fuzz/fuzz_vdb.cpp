// The volumes plugin's OpenVDB reading (plugins/volumes/vdb_file.cpp) on the bytes of a
// file, then the grid medium built from what it read (its majorant grid) and rays through
// it. A file gives grids that keep the reader's promises (float grids, cubic voxels,
// finite values) and a medium whose transmittances are finite and in [0, 1], or one line
// of error.
//
// fuzz-seeds: scenes/data/*.vdb tests/broken_scenes/volumes/*.vdb
// fuzz-libraries: lancer_volumes
// fuzz-options: -max_len=1048576
#include <sys/mman.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <new>
#include <string>

#include "core/media/tracking.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/vdb_file.h"
#include "tests/fuzz/fuzz_support.h"

// OpenVDB's block readers (bloscFromStream, unzipFromStream) allocate a compressed block's
// stated size with new[] before reading it. In the renderer, glibc serves such a block
// from mmap, where an untouched reservation costs no memory: the read stops at the file's
// end and the reader reports one line; a size that cannot be mapped throws
// std::bad_alloc, also one line. Under ASan the reservation itself is reported (beyond
// ASan's largest allocation, or libFuzzer's malloc limit), although nothing is touched.
// This target therefore serves array allocations above glibc's largest mmap threshold
// (32 MiB) from mmap as glibc does, outside ASan's allocator; what an input makes the
// reader touch still counts against -rss_limit_mb, and smaller arrays keep ASan's checks.
namespace {
constexpr size_t kMapAbove = size_t(32) << 20;
// The mapped blocks alive (OpenVDB frees a block right after reading it, and a throwing
// read frees it on the way out): the pointer and length of each, so that delete[] knows
// them. Other arrays come from malloc unchanged, so LeakSanitizer still sees their starts.
struct MappedBlock {
  void* p;
  size_t bytes;
};
std::mutex mappedMutex;
MappedBlock mapped[64];

bool unmapIfMapped(void* p) {
  std::lock_guard<std::mutex> lock(mappedMutex);
  for (MappedBlock& block : mapped)
    if (block.p == p) {
      munmap(p, block.bytes);
      block = {nullptr, 0};
      return true;
    }
  return false;
}
}  // namespace

void* operator new[](size_t n) {
  if (n > kMapAbove) {
    void* p = mmap(nullptr, n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    std::lock_guard<std::mutex> lock(mappedMutex);
    for (MappedBlock& block : mapped)
      if (!block.p) {
        block = {p, n};
        return p;
      }
    munmap(p, n);
    throw std::bad_alloc();  // 64 huge arrays at once: not a reader's temporary block
  }
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}

// Every array form that pairs with the delete[] below (libstdc++ allocates with the
// nothrow one).
void* operator new[](size_t n, const std::nothrow_t&) noexcept {
  try {
    return operator new[](n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

void operator delete[](void* p) noexcept {
  if (p && !unmapIfMapped(p)) std::free(p);
}

void operator delete[](void* p, size_t) noexcept {
  operator delete[](p);
}

void operator delete[](void* p, const std::nothrow_t&) noexcept {
  operator delete[](p);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    using namespace lancer;
    auto grids = readVdbGrids(bytes, "fuzz.vdb", {{"density", "density_grid"}});
    if (grids.size() != 1 || !grids[0]) fuzz::bug("no grid and no error");
    if (!checkRenderableGrid(*grids[0]).empty()) fuzz::bug("a grid the reader should have refused");
    // A small memory limit: a file that declares a huge grid must be refused by the budget.
    Json keys{{"sigma_s", 1.0}, {"majorant_cell", 4}};
    Params params(keys, "fuzz.json", "media.m");
    BuildContext context("fuzz.json", ".", uint64_t(1) << 28);
    VolumeGrids volume;
    volume.density = grids[0];
    volume.source = "fuzz";
    auto medium = makeGridMedium(volume, readGridMediumOptions(params), params, context);
    openvdb::CoordBBox box = grids[0]->evalActiveVoxelBoundingBox();
    openvdb::Vec3d centre = grids[0]->indexToWorld(box.getCenter());
    Vec3f target(float(centre.x()), float(centre.y()), float(centre.z()));
    for (int i = 0; i < 8; ++i) {
      Vec3f dir = normalize(Vec3f(float(i & 1) - 0.3f, float((i >> 1) & 1) - 0.6f, float(i >> 2) - 0.45f));
      SampleStream samples(1, uint64_t(i), 0);
      Color t = transmittance(*medium, target - dir * 1e3f, dir, 2e3f, samples);
      for (float c : {t.x, t.y, t.z})
        if (!(c >= 0 && c <= 1)) fuzz::bug("a transmittance outside [0, 1]");
    }
  });
  return 0;
}
