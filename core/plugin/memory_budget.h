// MemoryBudget: the memory a scene may take, checked while it is built, before the big
// allocations, so that a scene too large for the machine fails with one line naming its
// file and JSON path instead of ending in bad_alloc or the kernel's OOM killer (which
// leaves no message at all). The loader reserves the film; a factory reserves what it
// is about to build (a subdivision's refined mesh) through BuildContext::reserveMemory.
// The figures are estimates of the peak, not accounting: what matters is refusing a
// scene that cannot fit, early. The limit is --max-memory / max_memory=, else 80% of
// the machine's MemTotal.
#pragma once
#include <cstdint>
#include <string>

namespace lancer {

class Params;

// 80% of MemTotal (/proc/meminfo): room for the OS, the page cache and the libraries'
// own allocations. UINT64_MAX (no limit) when /proc/meminfo cannot be read.
uint64_t defaultMemoryLimit();

// "8G", "512M", "1.5G", "64K", "2T", "1000000" (bytes); K, M, G and T are powers of 1024,
// an optional "B" or "iB" may follow ("8GiB", "8GB"). Throws Error("expected a memory
// size such as 512M, 8G or 1T, got 'TEXT'") (callers prefix their option's name).
uint64_t parseMemorySize(const std::string& text);

// "512 bytes", "64.0 KiB", "1.5 GiB": what the messages print.
std::string formatBytes(uint64_t bytes);

// a * b, or UINT64_MAX when the product overflows (estimates of absurd scenes must not wrap).
uint64_t saturatingMul(uint64_t a, uint64_t b);
uint64_t saturatingAdd(uint64_t a, uint64_t b);

// What a TriangleMesh of that size takes once built: positions, normals and uvs
// (float), the indices, and Embree's BVH over it (about 2x the triangle data in a
// high-quality build's peak).
uint64_t triangleMeshBytes(uint64_t vertices, uint64_t triangles);

class MemoryBudget {
 public:
  explicit MemoryBudget(uint64_t limit = 0) : limit_(limit ? limit : defaultMemoryLimit()) {}
  uint64_t limit() const { return limit_; }
  uint64_t reserved() const { return reserved_; }
  // Adds `bytes` for `what` (the thing being built, "the film (W x H)") or fails at
  // params' key (a "" key names params' own path) with
  //   "WHAT would need 1.2 GiB, more than the memory limit of 64.0 MiB" or
  //   "WHAT would need 1.2 GiB, more than the 30.0 MiB left of the memory limit of 64.0 MiB".
  void reserve(uint64_t bytes, const std::string& what, const Params& params, const std::string& key);

 private:
  uint64_t limit_;
  uint64_t reserved_ = 0;
};

}  // namespace lancer
