#include "core/render/pass_runner.h"

#include <chrono>
#include <optional>

#include "core/error.h"
#include "core/passes/pass_cache.h"

namespace lancer {

std::vector<PassRecord> runPasses(const Scene& scene, RenderControl& control, int threads) {
  std::vector<PassRecord> records;
  for (size_t i = 0; i < scene.passes.size(); ++i) {
    const Pass& pass = *scene.passes[i];
    auto start = std::chrono::steady_clock::now();
    PassRecord record{pass.name, pass.type, 0, pass.cacheable(), false, ""};
    control.passIndex = int(i);
    control.passDone = 0;
    control.passTotal = 0;
    std::unique_ptr<PassResult> result;
    if (record.cacheable) {
      record.key = pass.cacheKey(scene);
      result = readCachedResult(pass, record.key);
      record.reused = result != nullptr;
    }
    // Computing: under the key's lock, so that a process that started on the same key
    // first finishes and this one reads its result (the workers of a batch share a bake).
    // The cache is read again once the lock is taken: the holder may have finished
    // between the first read and now, whether this process waited for it or not.
    std::optional<PassCacheLock> lock;
    if (!result && record.cacheable) {
      lock.emplace(pass, record.key, control.cancel);
      if (control.cancel.load()) throw Cancelled();
      result = readCachedResult(pass, record.key);
      record.reused = result != nullptr;
    }
    if (!result) {
      PassContext context(control.cancel, control.passDone, control.passTotal, threads);
      result = pass.run(scene, context);
      if (control.cancel.load()) throw Cancelled();
      if (!result)
        throw Error(scene.name + ": pass '" + pass.name + "' (" + pass.type + ") produced no result");
      if (record.cacheable) writeCachedResult(pass, record.key, *result);
    }
    record.summary = result->summary();
    scene.passResults.put(pass.name, std::move(result));
    record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    records.push_back(record);
  }
  control.passIndex = -1;
  return records;
}

}  // namespace lancer
