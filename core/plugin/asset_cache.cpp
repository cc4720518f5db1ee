#include "core/plugin/asset_cache.h"

#include <cstdlib>

#include "core/error.h"
#include "core/plugin/memory_budget.h"

namespace lancer {

namespace fs = std::filesystem;

AssetCache& AssetCache::global() {
  static AssetCache cache;
  return cache;
}

std::string AssetCache::keyOf(const std::string& kind, const fs::path& file, const std::string& variant) {
  std::error_code ec;
  fs::path canonical = fs::canonical(file, ec);
  if (ec) return "";
  const uintmax_t size = fs::file_size(canonical, ec);
  if (ec) return "";
  const auto mtime = fs::last_write_time(canonical, ec);
  if (ec) return "";
  // Each part with its length first: no two different keys read the same.
  std::string key;
  for (const std::string& part : {kind, canonical.string(), std::to_string(size),
                                  std::to_string(mtime.time_since_epoch().count()), variant})
    key += std::to_string(part.size()) + ':' + part + ';';
  return key;
}

std::shared_ptr<const void> AssetCache::find(const std::string& kind, const std::string& key, bool* reused) {
  std::lock_guard lock(mutex_);
  auto it = key.empty() ? entries_.end() : entries_.find(key);
  if (it == entries_.end()) {
    ++counts_[kind].loads;  // the caller loads it now
    return nullptr;
  }
  ++counts_[kind].reuses;
  if (reused) *reused = true;
  recency_.splice(recency_.begin(), recency_, it->second.second);
  return it->second.first.value;
}

void AssetCache::insert(const std::string& key, std::shared_ptr<const void> value, uint64_t bytes) {
  std::lock_guard lock(mutex_);
  // Not kept: a cache turned off, a value beyond the whole limit, a concurrent load that
  // kept its own.
  if (bytes > limitLocked() || entries_.count(key)) return;
  recency_.push_front(key);
  entries_.emplace(key, std::make_pair(Entry{std::move(value), bytes}, recency_.begin()));
  evict();
}

void AssetCache::evict() {
  uint64_t total = 0;
  for (const auto& [key, entry] : entries_) total += entry.first.bytes;
  while (total > limit_ && !recency_.empty()) {  // the least recently used first
    auto entry = entries_.find(recency_.back());
    total -= entry->second.first.bytes;
    entries_.erase(entry);
    recency_.pop_back();
  }
}

std::map<std::string, AssetCache::Counts> AssetCache::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

uint64_t AssetCache::limitLocked() const {
  if (!limitSet_) {
    const char* env = std::getenv("LANCER_ASSET_CACHE");
    if (env && *env) {
      try {
        limit_ = std::string(env) == "0" ? 0 : parseMemorySize(env);
      } catch (const Error& e) {
        throw Error(std::string("LANCER_ASSET_CACHE: ") + e.what());
      }
    } else {
      limit_ = defaultMemoryLimit() / 4;
    }
    limitSet_ = true;
  }
  return limit_;
}

uint64_t AssetCache::limitBytes() const {
  std::lock_guard lock(mutex_);
  return limitLocked();
}

void AssetCache::setLimitBytes(uint64_t bytes) {
  std::lock_guard lock(mutex_);
  limit_ = bytes;
  limitSet_ = true;
  evict();
}

void AssetCache::clear() {
  std::lock_guard lock(mutex_);
  entries_.clear();
  recency_.clear();
}

}  // namespace lancer
