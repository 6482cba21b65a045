// The identity of what is rendered, settings included: batch commands compare it with the hash
// stored in a finished render's stats to resume without re-rendering.
#pragma once

#include "scenedesc/scene_desc.h"

#include <string>

namespace gpm {

// Hex FNV-1a 64 of printScene(scene).
std::string sceneHash(const SceneDesc& scene);

} // namespace gpm
