// Passes: named work done before the image (a deep shadow map, a radiosity bake, a
// shadow z-buffer, a majorant grid). A scene asks for one in "passes": [...], or a part
// requires one while it is built (BuildContext::requirePass: a light asks for its deep
// shadow map). render() runs them inside its task arena, under the render's thread cap,
// progress and cancel, each timed as a phase of the report, before the first tile;
// loading a scene (`lancer info`) runs none. Results are kept by name in the scene's
// PassResults, where lights, materials and integrators look them up by type:
//
//   const DeepShadowMap* map = scene.passResults.find<DeepShadowMap>("lights[0].deep_shadows");
//
// A cacheable pass writes its result to the cache folder (core/passes/pass_cache.h)
// under a content hash of what it reads, so that a second render of an unchanged scene,
// or of the same scene from another camera or at a later frame, reads it back instead.
#pragma once
#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace lancer {

class EffectsBuilder;
struct Scene;

// What a running pass may use: progress (units of its own choosing) and cancellation.
// A pass polls cancelled() often enough to stop within a second; when it returns early
// because of it, render() discards the result and throws Cancelled.
class PassContext {
 public:
  PassContext(const std::atomic<bool>& cancel, std::atomic<int64_t>& done, std::atomic<int64_t>& total,
              int threads)
      : cancel_(cancel), done_(done), total_(total), threads_(threads) {}
  bool cancelled() const { return cancel_.load(std::memory_order_relaxed); }
  void setTotal(int64_t units) {
    total_ = units;
    done_ = 0;
  }
  void advance(int64_t units = 1) { done_.fetch_add(units, std::memory_order_relaxed); }
  // Worker threads of this render (the pass runs inside its TBB arena: tbb::parallel_for
  // in a pass uses exactly these).
  int threads() const { return threads_; }

 private:
  const std::atomic<bool>& cancel_;
  std::atomic<int64_t>& done_;
  std::atomic<int64_t>& total_;
  int threads_;
};

// A pass's product. Cacheable results serialise themselves (write), and their pass
// reads them back (Pass::readResult).
class PassResult {
 public:
  virtual ~PassResult() = default;
  virtual void write(std::ostream&) const {}
  // Figures for the render report's entry of the pass (a bake's element count and
  // residual), the same whether computed or read back from the cache; null for none.
  virtual nlohmann::ordered_json summary() const { return nullptr; }
};

class Pass {
 public:
  virtual ~Pass() = default;
  // The effects this pass calls for (default: an entry "pass NAME" that runs).
  virtual void declareEffects(EffectsBuilder& b) const;
  // Computes the result; may return early (any value) when ctx.cancelled().
  virtual std::unique_ptr<PassResult> run(const Scene& scene, PassContext& ctx) const = 0;

  // Caching. A cacheable pass returns a key that changes whenever anything it reads
  // changes (contentKey() below gives one for the usual case) and reads results back.
  virtual bool cacheable() const { return false; }
  virtual std::string cacheKey(const Scene&) const { return ""; }
  virtual std::unique_ptr<PassResult> readResult(std::istream&) const { return nullptr; }

  std::string name;  // results are kept under it: the entry's "name", or "passes[i]"
  std::string type;
  // The pass's own parameters as given (canonical JSON text), for cache keys.
  std::string parameters;
};

// Results by name; filled by render() before the first tile, read-only while tiles run.
class PassResults {
 public:
  template <typename T>
  const T* find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = results_.find(name);
    return it == results_.end() ? nullptr : dynamic_cast<const T*>(it->second.get());
  }
  bool has(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return results_.count(name) > 0;
  }
  void put(const std::string& name, std::shared_ptr<const PassResult> result) {
    std::lock_guard<std::mutex> lock(mutex_);
    results_[name] = std::move(result);
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const PassResult>> results_;
};

}  // namespace lancer
