// Submission limits (body, resolution, spp, photons, estimated memory, time, queue length) and
// the check that turns a parsed scene into located, readable refusals.
#pragma once

#include "scenedesc/scene_desc.h"

#include <cstdint>
#include <string>
#include <vector>

namespace gpm::server {

struct Limits {
    uint64_t maxBodyBytes = 64ull << 20; // request body (scene + uploaded meshes)
    uint32_t maxWidth = 4096, maxHeight = 4096;
    uint32_t maxSpp = 4096;
    uint64_t maxPhotons = 20'000'000;     // caustic + global stored photons
    uint64_t maxMemoryBytes = 4ull << 30; // estimateMemoryBytes() of one job
    double maxTimeLimit = 3600;           // seconds a job may render (also the default)
    uint64_t maxQueued = 1000;            // queued jobs before 503
};

struct LimitViolation {
    std::string path;    // "render.width"
    std::string message; // "width 8192 exceeds this server's limit of 4096"
};

std::vector<LimitViolation> checkLimits(const SceneDesc& scene, const Limits& limits);

} // namespace gpm::server
