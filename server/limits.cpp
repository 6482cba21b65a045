// Submission limit checks.
#include "server/limits.h"

#include "engine/memory_estimate.h"

#include <cstdio>

namespace gpm::server {

static std::string fmtBytes(uint64_t b) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / (1024.0 * 1024.0));
    return buf;
}

std::vector<LimitViolation> checkLimits(const SceneDesc& s, const Limits& l) {
    std::vector<LimitViolation> out;
    auto over = [&](const char* path, const char* what, uint64_t v, uint64_t max) {
        if (v > max)
            out.push_back({path, std::string(what) + " " + std::to_string(v) +
                                     " exceeds this server's limit of " + std::to_string(max)});
    };
    over("render.width", "width", s.render.width, l.maxWidth);
    over("render.height", "height", s.render.height, l.maxHeight);
    over("render.spp", "spp", s.render.spp, l.maxSpp);
    if (s.render.integrator != IntegratorKind::Pt)
        over("render.photons", "photons (caustic + global)",
             s.render.photons.caustic + s.render.photons.global, l.maxPhotons);
    uint64_t mem = estimateMemoryBytes(s);
    if (mem > l.maxMemoryBytes)
        out.push_back({"render", "estimated memory " + fmtBytes(mem) +
                                     " exceeds this server's limit of " +
                                     fmtBytes(l.maxMemoryBytes)});
    return out;
}

} // namespace gpm::server
