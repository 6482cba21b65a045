// A closed mesh seen as a convex solid: its distinct facet planes, when every vertex lies behind
// every plane. Two users: the vertex check of Scene::intersect (a point is inside when behind
// every plane) and the caustic emitter (a ray's entry and exit facets by the slab test).
#pragma once

#include "core/math.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpm {

struct MeshData;

struct ConvexSolid {
    bool convex = false;
    std::vector<Vec3f> normals; // distinct facet planes: dot(normal, x) = offset, outward
    std::vector<float> offsets;
    std::vector<uint32_t> planeOfTriangle; // per triangle, into normals / offsets
    // A vertex may sit this far in front of a plane and still count as convex (float facets).
    float tolerance = 0;

    size_t planes() const { return normals.size(); }
    // Signed distance of x from plane i (positive: outside).
    float distance(size_t i, const Vec3f& x) const { return dot(normals[i], x) - offsets[i]; }
    // The ray o + t·d (any t) against the solid: the entry and exit planes and their t. False
    // when the line misses (or grazes) the solid.
    bool slab(const Vec3f& o, const Vec3f& d, float& tIn, uint32_t& planeIn, float& tOut,
              uint32_t& planeOut) const;
};

// The convex solid of a mesh with unit triangle normals `normals` (as wound, outward for a closed
// mesh). Not convex (normals empty) when a vertex lies in front of a plane, or the mesh has more
// than maxTriangles triangles (the test is planes × vertices).
ConvexSolid convexSolidOf(const Vec3f* positions, size_t nv, const std::array<uint32_t, 3>* tris,
                          size_t nt, const Vec3f* normals, size_t maxTriangles = 4096);
// A triangle's unit normal by the right-hand rule: the Scene's (its triangles' normals) and the
// one convexSolidOf(MeshData) uses, so the two see the same planes.
inline Vec3f facetNormal(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
    return normalize(cross(b - a, c - a));
}
// The same for a mesh as described, with its triangles' facetNormals.
ConvexSolid convexSolidOf(const MeshData& mesh, size_t maxTriangles = 4096);

} // namespace gpm
