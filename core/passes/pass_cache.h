// The on-disk cache: $LANCER_CACHE_DIR, else $XDG_CACHE_HOME/lancer, else
// ~/.cache/lancer. Passes keep their results under passes/TYPE/KEY.bin (textures keep
// their converted images under textures/, with $LANCER_TEXTURE_CACHE as an override).
#pragma once
#include <atomic>
#include <filesystem>
#include <memory>
#include <string>

#include "core/passes/pass.h"

namespace lancer {

std::filesystem::path cacheDir();

// A 128-bit content hash (two FNV-1a streams) as 32 hex digits.
class ContentHash {
 public:
  ContentHash& add(const std::string& text);
  std::string hex() const;

 private:
  uint64_t a_ = 1469598103934665603ULL, b_ = 0x9ae16a3b2f90404fULL;
};

// The usual key of a pass: its type and parameters, the scene's JSON without what no
// pass of the world reads (camera, film, integrator, frame, the other passes) and, for
// each file the scene loaded, its path, size and modification time. A pass that reads
// the camera or the frame adds them itself.
std::string contentKey(const Scene& scene, const Pass& pass);

// The cached result of (pass, key), or null when there is none (or it does not read).
std::unique_ptr<PassResult> readCachedResult(const Pass& pass, const std::string& key);
// Writes atomically (temporary file, then rename); a cache that cannot be written is
// not an error: the render goes on and the next one recomputes.
bool writeCachedResult(const Pass& pass, const std::string& key, const PassResult& result);

// Held while a process computes (pass, key), so that other processes of the machine (the
// workers of a batch, sharing $LANCER_CACHE_DIR) wait for that result instead of computing
// it too: an flock on passes/TYPE/KEY.lock, polled every 20 ms while `cancel` stays false,
// and the file removed while still held when done. Best effort: where no lock file can be
// made, or the file system has no locks, or the wait is cancelled, nothing is held (held()
// false) and the caller computes, as it would without a lock.
class PassCacheLock {
 public:
  PassCacheLock(const Pass& pass, const std::string& key, const std::atomic<bool>& cancel);
  ~PassCacheLock();
  PassCacheLock(const PassCacheLock&) = delete;
  PassCacheLock& operator=(const PassCacheLock&) = delete;
  bool held() const { return fd_ >= 0; }
  bool waited() const { return waited_; }  // another process held it first

 private:
  int fd_ = -1;
  std::string path_;
  bool waited_ = false;
};

}  // namespace lancer
