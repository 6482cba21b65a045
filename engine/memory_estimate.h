// A deliberately rough upper estimate of a render's peak memory, checked before anything is
// allocated (`gpm render --max-memory-mb`, the job server's limits).
#pragma once

#include "scenedesc/scene_desc.h"

#include <cstdint>

namespace gpm {

// Film buffers (colour and AOVs: accumulation, output and the EXR copy), the triangles with
// Embree's BVH, the photon records (traced, then reordered into the kd-tree) and, for gpm, the
// per-photon history and group data used by grouping, plus the process itself.
uint64_t estimateMemoryBytes(const SceneDesc& scene);

} // namespace gpm
