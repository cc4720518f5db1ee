#include "plugins/textures/texture_system.h"

namespace lancer::textures {

namespace {

class TextureSystemOwner {
 public:
  TextureSystemOwner() : system_(OIIO::TextureSystem::create(/*shared=*/false)) {
    // Files that need a MIP pyramid or tiles are converted by the plugin beforehand
    // (texture_cache.cpp): the system never builds them on the fly.
    system_->attribute("automip", 0);
    system_->attribute("autotile", 0);
    // Values as stored: a straight-alpha file (PNG, TIFF) is not premultiplied on read.
    system_->attribute("unassociatedalpha", 1);
  }
  ~TextureSystemOwner() { OIIO::TextureSystem::destroy(system_, /*teardown_imagecache=*/true); }
  TextureSystemOwner(const TextureSystemOwner&) = delete;
  TextureSystemOwner& operator=(const TextureSystemOwner&) = delete;

  OIIO::TextureSystem& system() { return *system_; }

 private:
  OIIO::TextureSystem* system_;
};

// Trivially destructible, so it is safe in a library that may be unloaded.
thread_local OIIO::TextureSystem::Perthread* tlsInfo = nullptr;

}  // namespace

OIIO::TextureSystem& textureSystem() {
  static TextureSystemOwner owner;  // thread-safe first use; destroyed at unload
  return owner.system();
}

OIIO::TextureSystem::Perthread* textureThreadInfo() {
  if (!tlsInfo) tlsInfo = textureSystem().get_perthread_info();
  return tlsInfo;
}

}  // namespace lancer::textures
