#include "core/passes/pass_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>
#include <thread>

#include "core/scene/scene.h"

namespace lancer {

namespace fs = std::filesystem;

fs::path cacheDir() {
  if (const char* dir = std::getenv("LANCER_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "lancer";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : "/tmp") / ".cache" / "lancer";
}

ContentHash& ContentHash::add(const std::string& text) {
  // Two independent FNV-1a streams (different offsets; the second also folds in the
  // position) make a 128-bit key: a collision between two scenes is not a concern.
  uint64_t i = 0;
  for (unsigned char c : text) {
    a_ = (a_ ^ c) * 1099511628211ULL;
    b_ = (b_ ^ (c + (i++ << 8))) * 0x100000001b3ULL;
  }
  a_ = (a_ ^ 0xff) * 1099511628211ULL;  // a separator: add("ab").add("c") != add("a").add("bc")
  b_ = (b_ ^ 0xfe) * 0x100000001b3ULL;
  return *this;
}

std::string ContentHash::hex() const {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(a_),
                static_cast<unsigned long long>(b_));
  return buf;
}

std::string contentKey(const Scene& scene, const Pass& pass) {
  ContentHash h;
  h.add(pass.type).add(pass.parameters);
  nlohmann::ordered_json world = scene.json;
  if (world.is_object())
    for (const char* key : {"camera", "film", "integrator", "frame", "passes", "animation"}) world.erase(key);
  h.add(world.dump());
  for (const fs::path& file : scene.inputFiles) {
    std::error_code ec;
    auto size = fs::file_size(file, ec);
    auto time = fs::last_write_time(file, ec);
    h.add(file.string())
        .add(std::to_string(ec ? 0 : size))
        .add(std::to_string(ec ? 0 : time.time_since_epoch().count()));
  }
  return h.hex();
}

static fs::path entryPath(const Pass& pass, const std::string& key) {
  return cacheDir() / "passes" / pass.type / (key + ".bin");
}

PassCacheLock::PassCacheLock(const Pass& pass, const std::string& key, const std::atomic<bool>& cancel) {
  fs::path path = entryPath(pass, key);
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  path.replace_extension(".lock");
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) return;
  path_ = path.string();
  while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK && errno != EINTR) {  // a file system without locks
      ::close(fd_);
      fd_ = -1;
      return;
    }
    waited_ = true;
    if (cancel.load()) return;  // the caller sees the cancel and stops
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

PassCacheLock::~PassCacheLock() {
  if (fd_ < 0) return;
  // Removed while held, so no lock file stays behind. A process already waiting on this
  // file then locks a file no longer in the folder, while a newcomer makes a new one: both
  // may compute. That costs time, never correctness: the entry is written whole and
  // renamed, and the waiter reads the cache again before computing.
  ::unlink(path_.c_str());
  ::close(fd_);  // releases the lock
}

std::unique_ptr<PassResult> readCachedResult(const Pass& pass, const std::string& key) {
  std::ifstream in(entryPath(pass, key), std::ios::binary);
  if (!in) return nullptr;
  try {
    return pass.readResult(in);
  } catch (const std::exception&) {
    return nullptr;  // a damaged entry is recomputed (and overwritten)
  }
}

bool writeCachedResult(const Pass& pass, const std::string& key, const PassResult& result) {
  fs::path path = entryPath(pass, key);
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) return false;
  fs::path temporary = path;
  temporary += ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary);
    if (!out) return false;
    result.write(out);
    if (!out) {
      out.close();
      fs::remove(temporary, ec);
      return false;
    }
  }
  fs::rename(temporary, path, ec);
  if (ec) fs::remove(temporary, ec);
  return !ec;
}

}  // namespace lancer
