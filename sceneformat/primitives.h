// Primitive meshes (quad, icosphere, box) and applying an object transform to a mesh.
#pragma once

#include "scenedesc/scene_desc.h"

#include <array>

namespace gpm {

// Two triangles (0,1,2) and (0,2,3), one facet; the front side follows the vertex order
// (counter-clockwise seen from the front).
MeshData makeQuad(const std::array<Vec3f, 4>& v);
// Icosahedron subdivided `subdivisions` times (each triangle split in four, new vertices pushed
// onto the sphere): 20·4^s triangles, 10·4^s + 2 vertices, every triangle its own facet, outward.
MeshData makeSphere(const Vec3f& center, float radius, uint32_t subdivisions);
// 12 triangles, 6 facets (one per side), outward-facing.
MeshData makeBox(const Vec3f& lo, const Vec3f& hi);
// Positions into world space; a mirroring transform (negative determinant) flips the winding so
// the mesh stays outward-facing.
void transformMesh(MeshData& mesh, const Mat4& m);

} // namespace gpm
