// Image-texture loading: the bytes as an image file, read through the textures plugin as a
// scene's {"type": "image"} texture is: the header (OIIO), the colour-space choice, the
// conversion into the texture cache (make_texture, OCIO), the TextureSystem's handle and
// the pixel statistics. OIIO picks the format from the contents, since the file has no
// extension.
//
// Each input is its own file, removed after it with the cache entries it made, so that no
// cached state from one input (the cache's entries are named by path, size and time) can
// stand for another.
//
// fuzz-seeds: scenes/data/*.png scenes/data/*.exr tests/broken_scenes/textures/*
//
// Leaks are not looked for in the load (docs/hardening.md, "Suppressions"): on a
// truncated PNG, OpenImageIO's PngReadCallback assigns a std::string (ImageInput::geterror)
// and libpng's error handler then longjmps past its destructor: 31 bytes lost per corrupt
// file, inside OpenImageIO 2.4 (valgrind shows the whole stack). The frames are in the
// uninstrumented system libraries, which keep no frame pointers, so LeakSanitizer's stack
// ends in libstdc++ and no suppression by module or function can match it; the load runs
// under LeakSanitizer's disabler instead.
#include <cstdint>
#include <fstream>
#include <string>

#include "core/loader/scene_loader.h"
#include "tests/fuzz/fuzz_support.h"

#if defined(__SANITIZE_ADDRESS__)
#define LANCER_FUZZ_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LANCER_FUZZ_LSAN 1
#endif
#endif
#ifdef LANCER_FUZZ_LSAN
#include <sanitizer/lsan_interface.h>
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  lancer::fuzz::useScratchCaches();
  std::filesystem::create_directories(lancer::fuzz::scratchDir() / "images");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  static unsigned counter = 0;
  const fs::path file = lancer::fuzz::scratchDir() / "images" / ("input-" + std::to_string(counter++));
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  nlohmann::ordered_json scene = {
      {"textures", {{"t", {{"type", "image"}, {"file", file.string()}}}}},
      {"materials", {{"m", {{"type", "phong"}, {"kd", {{"texture", "t"}}}}}}},
      {"objects", nlohmann::ordered_json::array({{{"type", "sphere"}, {"material", "m"}}})}};
  lancer::fuzz::expectCleanResult([&] {
#ifdef LANCER_FUZZ_LSAN
    __lsan::ScopedDisabler noLeakChecks;
#endif
    lancer::loadSceneJson(scene, "fuzz.json", lancer::fuzz::scratchDir());
  });
  std::error_code ec;
  fs::remove(file, ec);
  fs::remove_all(lancer::fuzz::scratchDir() / "textures", ec);
  return 0;
}
