#include "core/passes/pass_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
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
  for (;;) {
    int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return;  // no lock file can be made here: no lock
    while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      if ((errno != EWOULDBLOCK && errno != EINTR) || cancel.load()) {  // no locks here, or cancelled
        ::close(fd);
        return;
      }
      waited_ = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // The holder before us removes the file when it is done: a lock on a file no longer
    // in the folder holds nothing, so take the one that is there now.
    struct stat held, named;
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      fd_ = fd;
      path_ = path.string();
      return;
    }
    ::close(fd);
  }
}

PassCacheLock::~PassCacheLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while held: no lock file stays behind
  ::close(fd_);             // releases the lock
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
