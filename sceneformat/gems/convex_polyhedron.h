// A convex polyhedron as the intersection of labelled half-spaces (gem facets), turned into a
// closed, outward, exactly planar triangle mesh. Internal to the gem generators.
#pragma once

#include "scenedesc/scene_desc.h"

#include <string>
#include <vector>

namespace gpm::gems {

// The half-space dot(n, x) <= d, n unit and outward; one facet of the stone.
struct FacetPlane {
    Vec3d n;
    double d = 0;
    std::string kind;     // facetKinds label
    int expectedVertices; // corners the designed facet has (for the "does it close" check)
};

// A plane through three points, oriented so that `inside` is on its inner side.
FacetPlane planeThrough(const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& inside,
                        std::string kind, int expectedVertices);
// The point common to three planes; false when they are (nearly) dependent.
bool intersect3(const FacetPlane& a, const FacetPlane& b, const FacetPlane& c, Vec3d& out);

struct Polyhedron {
    std::vector<Vec3d> vertices;
    // One convex polygon per input plane (counter-clockwise seen from outside), empty when the
    // plane does not bound the solid with positive area.
    std::vector<std::vector<uint32_t>> faces;
};

// Vertices are the feasible triple intersections, merged within 1e-9·scale; a face is every
// vertex on its plane, so neighbouring faces always share the same vertices (no T-junctions).
Polyhedron intersectHalfSpaces(const std::vector<FacetPlane>& planes, double scale);

// Problems with the solid against the design: missing facets, facets with the wrong number of
// corners (a facet plane cutting where it should not). Empty when the stone closes as designed.
std::vector<std::string> checkDesign(const std::vector<FacetPlane>& planes, const Polyhedron& p);

// Splits every horizontal edge longer than `maxLength` into equal pieces, the same points in
// both faces that share the edge (so the mesh stays closed). Thin girdle bands then triangulate
// into fat pieces; the step rows, table and halves next to them get the same points.
void refineHorizontalEdges(Polyhedron& p, double maxLength, double scale);

// Every directed edge once and its reverse once, and a positive volume: the last guard before a
// stone's mesh leaves the generators.
bool isClosedOutward(const MeshData& mesh);

// Triangulates every face with the largest possible smallest angle (interval dynamic programme
// over the polygon's corners); one facet id and kind per non-empty face.
MeshData toMesh(const std::vector<FacetPlane>& planes, const Polyhedron& p);

} // namespace gpm::gems
