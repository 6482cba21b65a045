// Whether a ray spawned off a surface provably meets nothing, so it need not be cast: it leaves
// its object for good and misses every other box. Most of the diamond's unstored caustic
// photons end so, leaving the crown upwards, and so do many camera paths out of the stone; Embree
// would spend a traversal to learn it. Scene owns two: one for photons, to which an area light's
// quad is black (a photon ends there as on a miss), and one for radiance, which must see it.
#pragma once

#include "core/math.h"
#include "core/ray.h"

#include <cstdint>
#include <vector>

namespace gpm {

class Scene;

class EscapeTest {
public:
    EscapeTest() = default;
    // Boxes of the scene's objects, and of its area lights' quads when `lightsBlock`; off when
    // there are more than kMaxBoxes, where Embree's BVH answers faster than a list of boxes.
    EscapeTest(const Scene& scene, bool lightsBlock);

    // True when `spawned` (a ray spawned off `hit`) cannot meet anything: it leaves `hit`'s
    // object for good (outward from a convex solid, or off a plane) and its half-line misses
    // every other box, widened well past float rounding. Then intersect() would miss.
    // Inline up to the leave test: most rays spawned inside a stone go back in and stop there.
    bool escapes(const Hit& hit, const Ray& spawned) const {
        if (!m_enabled || hit.object >= m_leaves.size()) return false;
        float c = dot(spawned.d, hit.ng);
        switch (m_leaves[hit.object]) {
        case kConvex: // ng outward as wound: the half-line stays beyond the hit facet's plane
            if (!(c > 0)) return false;
            break;
        case kPlanar: // spawned to the side it leaves towards, it never comes back
            if (!(c != 0)) return false;
            break;
        case kStays:
            return false;
        }
        return missesOtherBoxes(hit.object, spawned);
    }

    bool enabled() const { return m_enabled; }

    static constexpr size_t kMaxBoxes = 8;

private:
    // How a spawned ray can leave an object for good: outward from a convex solid, off a plane
    // to either side, or not provably at all.
    enum Leave : uint8_t { kStays, kConvex, kPlanar };
    // Whether the half-line misses every box but object `self`'s.
    bool missesOtherBoxes(uint32_t self, const Ray& ray) const;

    std::vector<Bounds3f> m_boxes; // per object, then per area light when they block; widened
    std::vector<Leave> m_leaves;   // per object
    bool m_enabled = false;
};

} // namespace gpm
