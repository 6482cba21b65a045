// The leave kind and widened box per object, and the slab test of a spawned half-line against
// the boxes.
#include "engine/scene/escape_test.h"

#include "engine/scene/scene.h"

#include <algorithm>

namespace gpm {

EscapeTest::EscapeTest(const Scene& scene, bool lightsBlock) {
    const auto& objects = scene.objects();
    size_t quads = 0;
    for (const Light& l : scene.lights()) quads += l.isArea() ? 1 : 0;
    if (objects.empty() || objects.size() + (lightsBlock ? quads : 0) > kMaxBoxes) return;
    // A margin far above the slab test's rounding (a few ulps of the coordinates and of t·d)
    // and far below any useful box: a thousandth of the scene's largest coordinate.
    const Bounds3f& sb = scene.bounds();
    const float margin = 1e-3f * std::max(maxComponent(vmax(vabs(sb.lo), vabs(sb.hi))), 1e-6f);
    auto add = [&](Bounds3f b) {
        const Vec3f m(margin, margin, margin);
        b.lo = b.lo - m, b.hi = b.hi + m;
        m_boxes.push_back(b);
    };
    for (size_t i = 0; i < objects.size(); ++i) {
        if (scene.objectBounds(i).empty()) return;
        add(scene.objectBounds(i));
        m_leaves.push_back(scene.convexSolid(i) ? kConvex : scene.isPlanar(i) ? kPlanar : kStays);
    }
    if (lightsBlock)
        for (const Light& l : scene.lights()) {
            if (!l.isArea()) continue;
            Bounds3f b;
            for (const Vec3f& p : {l.corner(), l.corner() + l.edgeU(), l.corner() + l.edgeV(),
                                   l.corner() + l.edgeU() + l.edgeV()})
                b.expand(p);
            add(b);
        }
    m_enabled = true;
}

bool EscapeTest::missesOtherBoxes(uint32_t self, const Ray& ray) const {
    const Vec3f& o = ray.o;
    const Vec3f& d = ray.d;
    if (!isFinite(o) || !isFinite(d)) return false;
    // Read only on the axes where d is not 0.
    const Vec3f inv(d.x != 0 ? 1.0f / d.x : 0.0f, d.y != 0 ? 1.0f / d.y : 0.0f,
                    d.z != 0 ? 1.0f / d.z : 0.0f);
    for (size_t i = 0; i < m_boxes.size(); ++i) {
        if (i == self) continue;
        const Bounds3f& b = m_boxes[i];
        float tNear = std::max(ray.tmin, 0.0f), tFar = ray.tmax;
        bool meets = true;
        for (int a = 0; a < 3 && meets; ++a) {
            if (d[a] == 0) {
                meets = o[a] >= b.lo[a] && o[a] <= b.hi[a];
                continue;
            }
            float t0 = (b.lo[a] - o[a]) * inv[a], t1 = (b.hi[a] - o[a]) * inv[a];
            if (t0 > t1) std::swap(t0, t1);
            tNear = std::max(tNear, t0);
            tFar = std::min(tFar, t1);
            meets = tNear <= tFar;
        }
        if (meets) return false;
    }
    return true;
}

} // namespace gpm
