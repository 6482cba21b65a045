// A SceneDesc back to scene-language YAML, every default written out; parse(print(x)) == x. The
// printed text is also the scene's identity (scene_hash.h).
#pragma once

#include "scenedesc/scene_desc.h"

#include <string>

namespace gpm {

// The fully defaulted scene as YAML in the scene language.
std::string printScene(const SceneDesc& scene);

} // namespace gpm
