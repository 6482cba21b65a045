// Test helper for grouping: a photon record as the photon pass stores it, of relative power 1.
#pragma once

#include "engine/photon_map/photon.h"

#include <cstdint>

namespace gpm::testing {

// A photon at p that arrived from direction wi (pointing back along its path), on `facet`.
inline Photon testPhoton(const Vec3f& p, const Vec3f& wi, uint32_t facet, uint32_t index) {
    Photon ph{};
    ph.position = p;
    ph.setRelativePower({1, 1, 1});
    ph.direction = encodeOctahedral(wi);
    ph.facet = facet;
    ph.index = index;
    return ph;
}

} // namespace gpm::testing
