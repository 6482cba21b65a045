// Shared steps of the batch commands (`gpm catalog`, `gpm reproduce`, `gpm study`): scaling a
// scene down for quick runs, and rendering one item to disk unless its outputs are complete.
#pragma once

#include "core/files.h"
#include "core/image.h"
#include "core/stats.h"
#include "scenedesc/scene_desc.h"

#include <atomic>
#include <functional>
#include <string>

namespace gpm {

// Scales resolution by f (at least 8 px a side) and photon counts by f² (at least 200 each,
// a disabled global map stays disabled), so photons per pixel stay about the same. f = 1: no-op.
void applyScale(SceneDesc& scene, double f);

// Filesystem-safe item name (core/files.h's safeFileName, kept under this name for the batch
// commands).
inline std::string safeItemName(const std::string& name, const std::string& fallback) {
    return safeFileName(name, fallback);
}

struct BatchItem {
    SceneDesc scene;
    std::string dir, name;
    bool resume = true; // skip when outputsComplete() for this scene's hash
    const std::atomic<bool>* cancel = nullptr;
};

struct BatchResult {
    bool ok = false;
    bool skipped = false;   // outputs were already complete
    std::string error;      // when !ok
    RenderStats stats;      // the render's (or the stored) statistics, with the scene hash
    Image image;            // the rendered (or stored) EXR's pixels; empty when !ok
    double wallSeconds = 0; // this run's wall time (the stored total_s when skipped)
};

// Renders item.scene to item.dir/item.name.{exr,png,stats.json,stats.md} (float EXR, so metrics
// read back exactly what was rendered), storing sceneHash() in the stats. `log` gets one line
// per phase change and per 25% of the render phase; may be empty.
BatchResult renderBatchItem(const BatchItem& item,
                            const std::function<void(const std::string&)>& log = {});

} // namespace gpm
