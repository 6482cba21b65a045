// The scene hash: FNV-1a 64 over the printed scene, so equal settings give equal hashes.
#include "scenedesc/scene_hash.h"

#include "scenedesc/printer.h"

#include <cstdint>
#include <cstdio>

namespace gpm {

std::string sceneHash(const SceneDesc& scene) {
    std::string text = printScene(scene);
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

} // namespace gpm
