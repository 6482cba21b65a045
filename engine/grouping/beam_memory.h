// What grouped photon mapping carries from one progressive pass to the next (docs/gpm.md, "Beams
// across passes"): the first pass's facet merge, so a beam keeps the same merged intersection
// history in every pass, and each history's outline so far, so a beam's boundary grows with
// every pass's photons towards the beam's true footprint instead of being drawn anew around one
// pass's few photons (which cuts off the light between them and the real edge).
#pragma once

#include "core/math.h"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace gpm {

struct BeamMemory {
    bool merged = false;          // `labels` hold the first pass's merge
    std::vector<uint32_t> labels; // facet id -> merged label (empty: none merged)
    // By merged-history hash (hashHistory): the outline points of that beam's boundary so far,
    // in world space. 64-bit hashes; the clustering confirms histories word by word within a
    // pass, across passes the hash alone names a beam.
    std::unordered_map<uint64_t, std::vector<Vec3f>> outlines;
    void clear() {
        merged = false;
        labels.clear();
        outlines.clear();
    }
};

} // namespace gpm
