#include "core/plugin/registry.h"

#include "core/error.h"

namespace lancer {

const char* categoryName(TypeCategory c) {
  switch (c) {
    case TypeCategory::Shape: return "shape";
    case TypeCategory::Material: return "material";
    case TypeCategory::Texture: return "texture";
    case TypeCategory::Light: return "light";
    case TypeCategory::Integrator: return "integrator";
    case TypeCategory::Camera: return "camera";
    case TypeCategory::Accelerator: return "accelerator";
    case TypeCategory::Medium: return "medium";
  }
  return "?";
}

Registry& Registry::global() {
  static Registry registry;
  return registry;
}

void Registry::add(TypeCategory category, const std::string& name, std::shared_ptr<void> factory) {
  std::lock_guard lock(mutex_);
  if (loading_) {
    pending_.push_back({category, name, std::move(factory)});
    return;
  }
  entries_[{category, name}] = Entry{std::move(factory), ""};
}

bool Registry::has(TypeCategory category, const std::string& name) const {
  std::lock_guard lock(mutex_);
  return entries_.count({category, name}) > 0;
}

std::string Registry::providerOf(TypeCategory category, const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = entries_.find({category, name});
  return it == entries_.end() ? "" : it->second.provider;
}

std::vector<std::string> Registry::names(TypeCategory category) const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [key, entry] : entries_)
    if (key.first == category) out.push_back(key.second);
  return out;
}

const void* Registry::findRaw(TypeCategory category, const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = entries_.find({category, name});
  return it == entries_.end() ? nullptr : it->second.factory.get();
}

void Registry::beginPlugin(const std::string& pluginName) {
  std::lock_guard lock(mutex_);
  loading_ = true;
  loadingPlugin_ = pluginName;
  pending_.clear();
}

void Registry::commitPlugin() {
  std::lock_guard lock(mutex_);
  for (auto& p : pending_) entries_[{p.category, p.name}] = Entry{std::move(p.factory), loadingPlugin_};
  pending_.clear();
  loading_ = false;
}

void Registry::discardPlugin() {
  std::lock_guard lock(mutex_);
  pending_.clear();
  loading_ = false;
}

}  // namespace lancer
