#include "core/render/output.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>

#include "core/error.h"
#include "core/render/report.h"

namespace lancer {

std::string defaultReportPath(const std::string& imagePath) {
  std::filesystem::path p(imagePath);
  return (p.parent_path() / (p.stem().string() + ".report.json")).string();
}

ImageChannels filmImage(const Scene& scene, const RenderResult& result) {
  ImageChannels image = result.film.resolve(result.spp, scene.film.aovs);
  image.attributes = {{"lancer:version", std::string(LANCER_VERSION)},
                      {"lancer:spp", result.spp},
                      {"lancer:seed", int(scene.film.seed)},
                      {"lancer:sampler", scene.film.sampler},
                      {"lancer:scene_hash", scene.hash},
                      {"lancer:integrator", scene.integratorSettings.type}};
  return image;
}

void checkOutputPaths(const OutputPaths& paths) {
  namespace fs = std::filesystem;
  auto checkFile = [](const std::string& path) {
    fs::path target(path), dir = target.parent_path();
    std::error_code ec;
    if (target.filename().empty()) throw Error(path + ": not a file name");
    if (fs::is_directory(target, ec)) throw Error(path + ": is a folder, not a file");
    if (!dir.empty() && !fs::is_directory(dir, ec))
      throw Error(path + ": folder " + dir.string() + (fs::exists(dir, ec) ? " is not a folder" : " does not exist"));
  };
  checkFile(paths.image);
  if (!paths.preview.empty()) {
    checkFile(paths.preview);
    if (!isPreviewExtension(paths.preview))
      throw Error(paths.preview + ": unsupported preview format \"" + fs::path(paths.preview).extension().string() +
                  "\" (expected .png, .jpg or .jpeg)");
  }
  checkFile(paths.report.empty() ? defaultReportPath(paths.image) : paths.report);
}

namespace {

// An exclusive flock on the image's folder for as long as one render writes its files.
// Each file is renamed into place whole, but two renders writing one path at once (two
// processes, or Python threads) could still leave the image of one beside the report of
// the other; under the lock the last render's files are all that remain. flock on the
// folder itself creates no lock file, and locks of separate open()s exclude each other
// even within one process. Best effort: a folder that cannot be locked is written anyway.
class FolderLock {
 public:
  explicit FolderLock(const std::string& file) {
    std::filesystem::path dir = std::filesystem::path(file).parent_path();
    fd_ = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ >= 0)
      while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
      }
  }
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

double writeOutputs(const Scene& scene, const RenderResult& result, const OutputPaths& paths) {
  checkOutputPaths(paths);
  FolderLock lock(paths.image);
  auto start = std::chrono::steady_clock::now();
  ImageChannels image = filmImage(scene, result);
  if (isPreviewExtension(paths.image)) writePreview(image, paths.image, scene.film.view);
  else writeExr(image, paths.image);
  if (!paths.preview.empty()) writePreview(image, paths.preview, scene.film.view);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::ordered_json report = renderReport(scene, result);
  report["phases_seconds"]["write"] = seconds;
  report["outputs"] = {{"image", paths.image}};
  if (!paths.preview.empty()) report["outputs"]["preview"] = paths.preview;
  writeJsonFile(report, paths.report.empty() ? defaultReportPath(paths.image) : paths.report);
  return seconds;
}

}  // namespace lancer
