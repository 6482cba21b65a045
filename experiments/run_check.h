// Whether a render's outputs on disk are complete and belong to a given scene, so batch commands
// (`gpm catalog`, `gpm reproduce`, `gpm study`) can resume and skip finished items.
#pragma once

#include "core/stats.h"
#include "scenedesc/scene_desc.h"
#include "scenedesc/scene_hash.h"

#include <optional>
#include <string>

namespace gpm {

// The stats key the hash is stored under: section "scene", key "hash".
inline constexpr const char* kSceneHashSection = "scene";
inline constexpr const char* kSceneHashKey = "hash";

// True when DIR/NAME.exr reads with the scene's size, DIR/NAME.png exists and DIR/NAME.stats.json
// parses and carries `hash`. `why` says what is missing otherwise. `stats` receives the stats.
bool outputsComplete(const std::string& dir, const std::string& name, const std::string& hash,
                     int width, int height, std::string* why = nullptr,
                     RenderStats* stats = nullptr);

// Reads DIR/NAME.stats.json; nothing if missing or unparsable.
std::optional<RenderStats> readStatsFile(const std::string& path);

} // namespace gpm
