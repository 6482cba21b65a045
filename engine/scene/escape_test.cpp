// Boxes and leave kinds per object; the slab test of a spawned half-line against the boxes.
#include "engine/scene/escape_test.h"

#include "engine/scene/convex_solid.h"
#include "engine/scene/scene.h"

#include <algorithm>
#include <cmath>

namespace gpm {

namespace {

// Whether every vertex lies on the plane of the mesh's first proper triangle, within 1e-6 of
// its coordinate scale: a tenth of the clearance a spawned ray keeps (offsetRayOrigin, 1e-5),
// so a ray spawned off one side moves away from every triangle of the mesh.
bool isPlanar(const MeshData& mesh) {
    float scale = 0;
    for (const Vec3f& p : mesh.positions) scale = std::max(scale, maxComponent(vabs(p)));
    for (const auto& t : mesh.triangles) {
        const Vec3f& a = mesh.positions[t[0]];
        Vec3f n = cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a);
        float len = length(n);
        if (!(len > 0)) continue;
        n = n / len;
        for (const Vec3f& p : mesh.positions)
            if (!(std::abs(dot(n, p - a)) <= 1e-6f * scale)) return false;
        return true;
    }
    return false;
}

} // namespace

EscapeTest::EscapeTest(const Scene& scene, bool lightsBlock) {
    const auto& objects = scene.objects();
    size_t quads = 0;
    for (const Light& l : scene.lights()) quads += l.isArea() ? 1 : 0;
    if (objects.empty() || objects.size() + (lightsBlock ? quads : 0) > kMaxBoxes) return;
    // A margin far above the slab test's rounding (a few ulps of the coordinates and of t·d)
    // and far below any useful box: a thousandth of the scene's largest coordinate.
    const Bounds3f& sb = scene.bounds();
    const float margin = 1e-3f * std::max(maxComponent(vmax(vabs(sb.lo), vabs(sb.hi))), 1e-6f);
    for (size_t i = 0; i < objects.size(); ++i) {
        const MeshData& mesh = *objects[i].mesh;
        Bounds3f b;
        for (const Vec3f& p : mesh.positions) b.expand(p);
        if (b.empty()) return;
        addBox(b.lo, b.hi, margin);
        m_leaves.push_back(scene.convexSolid(i) ? 1 : isPlanar(mesh) ? 2 : 0);
    }
    if (lightsBlock)
        for (const Light& l : scene.lights()) {
            if (!l.isArea()) continue;
            Bounds3f b;
            for (const Vec3f& p : {l.corner(), l.corner() + l.edgeU(), l.corner() + l.edgeV(),
                                   l.corner() + l.edgeU() + l.edgeV()})
                b.expand(p);
            addBox(b.lo, b.hi, margin);
        }
    m_enabled = true;
}

void EscapeTest::addBox(const Vec3f& lo, const Vec3f& hi, float margin) {
    const Vec3f m(margin, margin, margin);
    m_boxes.push_back({lo - m, hi + m});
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
        const Box& b = m_boxes[i];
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
