// The textures plugin's one OpenImageIO TextureSystem, shared by every image texture of
// every scene the process loads: created on first use, destroyed when the plugin is
// unloaded (its static destructor runs at dlclose or at exit). It is a private system,
// not OIIO's process-wide shared one, so nothing else in the process changes its options
// or competes for its tile cache.
#pragma once
#include <OpenImageIO/texture.h>

namespace lancer::textures {

OIIO::TextureSystem& textureSystem();

// The calling thread's Perthread record of textureSystem(), looked up through OIIO's
// thread-specific pointer once per thread and then kept in a thread_local, so a lookup
// skips that retrieval. OIIO owns the record and frees it when the thread ends.
OIIO::TextureSystem::Perthread* textureThreadInfo();

}  // namespace lancer::textures
