// What every fuzz target shares (docs/hardening.md). A target is one file, fuzz_NAME.cpp,
// defining LLVMFuzzerTestOneInput; CMakeLists.txt reads its "// fuzz-..." header lines.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>

#include "core/error.h"

namespace lancer::fuzz {

// The repository, for inputs that name files the seeds use (meshes, textures).
inline std::filesystem::path sourceDir() {
  return LANCER_SOURCE_DIR;
}

[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "fuzz: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();  // libFuzzer saves the input as a crash-* artifact
}

// Runs f on one input. A bad input must end in a lancer::Error whose message is one
// non-empty line (the contract of core/error.h, which the command line prints as is); any
// other exception escaping is a bug ("internal error" on the command line), and so is a
// message of several lines or with other control characters (raw bytes of the input).
template <typename F>
void expectCleanResult(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.empty()) bug("empty error message");
    for (unsigned char c : message)
      if (c < 0x20 || c == 0x7f)
        bug("error message with control characters (not one clean line): " + message);
  } catch (const std::exception& e) {
    bug(std::string("an exception that is not a lancer::Error: ") + e.what());
  }
}

// A private folder for this process under the system's temporary folder, made on first
// use and removed at exit, for the targets that need files (caches, images on disk):
// no target writes anywhere else.
inline const std::filesystem::path& scratchDir() {
  // Never destroyed: the exit handler below runs after the destructors of statics made
  // before it was registered, this one included.
  static const std::filesystem::path* dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "lancer-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) bug("cannot make a temporary folder");
    auto* made = new std::filesystem::path(pattern);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratchDir(), ec);
    });
    return made;
  }();
  return *dir;
}

// The pass and texture caches in the scratch folder, never in ~/.cache.
inline void useScratchCaches() {
  setenv("LANCER_CACHE_DIR", (scratchDir() / "cache").c_str(), 1);
  setenv("LANCER_TEXTURE_CACHE", (scratchDir() / "textures").c_str(), 1);
}

}  // namespace lancer::fuzz
