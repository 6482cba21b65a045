// Facet planes of a convex mesh and the slab test against them.
#include "engine/scene/convex_solid.h"

#include "core/ray.h"
#include "scenedesc/scene_desc.h"

#include <algorithm>
#include <cmath>

namespace gpm {

ConvexSolid convexSolidOf(const MeshData& mesh, size_t maxTriangles) {
    std::vector<Vec3f> normals;
    normals.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles)
        normals.push_back(
            facetNormal(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]));
    return convexSolidOf(mesh.positions.data(), mesh.positions.size(), mesh.triangles.data(),
                         mesh.triangles.size(), normals.data(), maxTriangles);
}

ConvexSolid convexSolidOf(const Vec3f* positions, size_t nv, const std::array<uint32_t, 3>* tris,
                          size_t nt, const Vec3f* normals, size_t maxTriangles) {
    ConvexSolid s;
    if (nt == 0 || nt > maxTriangles) return s;
    float scale = 0;
    for (size_t v = 0; v < nv; ++v) scale = std::max(scale, maxComponent(vabs(positions[v])));
    s.tolerance = 1e-6f * scale;
    s.planeOfTriangle.resize(nt);
    s.convex = true;
    for (size_t t = 0; t < nt && s.convex; ++t) {
        const Vec3f& n = normals[t];
        if (!(lengthSquared(n) > 0.5f)) return ConvexSolid{}; // degenerate triangle
        float off = dot(n, positions[tris[t][0]]);
        size_t known = s.normals.size();
        for (size_t i = 0; i < s.normals.size() && known == s.normals.size(); ++i)
            if (dot(s.normals[i], n) > 1 - 1e-6f && std::abs(s.offsets[i] - off) <= s.tolerance)
                known = i;
        s.planeOfTriangle[t] = uint32_t(known);
        if (known < s.normals.size()) continue;
        for (size_t v = 0; v < nv && s.convex; ++v)
            if (dot(n, positions[v]) - off > s.tolerance) s.convex = false;
        s.normals.push_back(n);
        s.offsets.push_back(off);
    }
    if (!s.convex) return ConvexSolid{};
    return s;
}

bool ConvexSolid::slab(const Vec3f& o, const Vec3f& d, float& tIn, uint32_t& planeIn, float& tOut,
                       uint32_t& planeOut) const {
    tIn = -kInfinity, tOut = kInfinity;
    planeIn = planeOut = UINT32_MAX;
    for (size_t i = 0; i < normals.size(); ++i) {
        float dn = dot(normals[i], d);
        float dist = offsets[i] - dot(normals[i], o); // positive: o behind the plane
        if (dn < 0) {
            float t = dist / dn;
            if (t > tIn) tIn = t, planeIn = uint32_t(i);
        } else if (dn > 0) {
            float t = dist / dn;
            if (t < tOut) tOut = t, planeOut = uint32_t(i);
        } else if (dist < 0) {
            return false; // parallel to a plane and in front of it
        }
    }
    return planeIn != UINT32_MAX && planeOut != UINT32_MAX && tIn < tOut;
}

} // namespace gpm
