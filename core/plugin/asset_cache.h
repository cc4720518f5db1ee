// AssetCache: what a scene reads from files (a mesh, an OpenVDB grid, an environment
// map, a texture's preparation), kept in the process after the scene is gone, so that the
// next scene naming the same unchanged file does not parse it again. A batch worker that
// renders frame after frame of one shot (python/lancer/batch.py) loads each asset once.
//
// An entry is keyed by what was read and how: a kind ("mesh", "vdb grids"), the file's
// canonical path, its size and modification time (an edited file is a new entry), and a
// variant for what else the reader took (the grid names). Entries are immutable and
// shared (std::shared_ptr<const T>): scenes hold them while they live.
//
// Size: the cache keeps at most limitBytes() of entries, dropping the least recently used
// first. (Scenes copy a mesh's arrays and share grids, so a kept mesh costs its size once
// more.) The limit is $LANCER_ASSET_CACHE (a memory size: "2G"; "0" turns the cache off), else
// a quarter of defaultMemoryLimit().
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace lancer {

// One asset a scene used, for its report.
struct AssetUse {
  std::string kind, file;  // the file as the scene names it
  bool reused = false;     // from the cache, not read
};

// The bytes of vectors' elements: the size of most assets.
template <typename... Vectors>
uint64_t vectorBytes(const Vectors&... v) {
  return (uint64_t(0) + ... + uint64_t(v.size() * sizeof(typename Vectors::value_type)));
}

class AssetCache {
 public:
  static AssetCache& global();

  // The entry for (kind, file, variant), or load() called and its result kept. `bytes` is
  // the value's size in memory. load()'s exceptions pass through and nothing is kept.
  // *reused (if given) is set true when the entry was there.
  template <typename T>
  std::shared_ptr<const T> get(const std::string& kind, const std::filesystem::path& file,
                               const std::string& variant,
                               const std::function<std::shared_ptr<const T>()>& load,
                               const std::function<uint64_t(const T&)>& bytes, bool* reused = nullptr) {
    // The file's identity is taken once, before reading: a file replaced while it is read
    // is kept under the identity it had before, so the next scene sees the change.
    const std::string key = keyOf(kind, file, variant);
    std::shared_ptr<const void> found = find(kind, key, reused);
    if (found) return std::static_pointer_cast<const T>(found);
    std::shared_ptr<const T> value = load();
    if (!key.empty() && keyOf(kind, file, variant) == key) insert(key, value, bytes(*value));
    return value;
  }

  struct Counts {
    uint64_t loads = 0, reuses = 0;
  };
  // Per kind: files read (load() ran) and reused since the process started.
  std::map<std::string, Counts> counts() const;
  uint64_t limitBytes() const;
  void setLimitBytes(uint64_t bytes);
  void clear();

 private:
  struct Entry {
    std::shared_ptr<const void> value;
    uint64_t bytes = 0;
  };
  std::shared_ptr<const void> find(const std::string& kind, const std::string& key, bool* reused);
  void insert(const std::string& key, std::shared_ptr<const void> value, uint64_t bytes);
  void evict();                  // with mutex_ held
  uint64_t limitLocked() const;  // with mutex_ held
  static std::string keyOf(const std::string& kind, const std::filesystem::path& file,
                           const std::string& variant);

  mutable std::mutex mutex_;
  std::list<std::string> recency_;  // most recent first
  std::map<std::string, std::pair<Entry, std::list<std::string>::iterator>> entries_;
  std::map<std::string, Counts> counts_;
  mutable uint64_t limit_ = 0;  // read from the environment on first use
  mutable bool limitSet_ = false;
};

}  // namespace lancer
