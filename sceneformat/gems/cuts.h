// The facet planes of each cut (internal to the gem generators; see docs/gems.md).
#pragma once

#include "sceneformat/gems/convex_polyhedron.h"

#include <array>
#include <string>
#include <vector>

namespace gpm::gems {

// Degrees to radians, for the cuts' angles (given in degrees, as cutters give them).
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A brilliant-style outline: 16 girdle key points in order around the stone (even = main
// positions under bezels and pavilion mains, odd = half positions under the star tips), with the
// outward horizontal normal of the outline there; y is ignored.
struct KeyOutline {
    std::array<Vec3d, 16> point, normal;
    // Table corner inset / crown inset at each key point: 1 on a smooth outline (bezel at the
    // crown angle). At the pear's point the table corner sits `table` of the way from the culet
    // to the point instead (scale = distance / half width), well inside the inner offset curve's
    // corner, so the neighbouring bezels meet beside the table point, not on it; that bezel is
    // shallower than the crown angle.
    std::array<double, 16> insetScale{};
    Vec3d culet;      // horizontal position of the pointed culet
    double halfWidth; // pavilion depth = halfWidth · tan(pavilion angle)
};

KeyOutline roundOutline(double diameter);
KeyOutline pearOutline(double width, double ratio);

// The fancy brilliants (fancy_outlines.cpp): length along x, width along z, centred on the
// origin, culet under the centre. Marquise and heart keep key 0 at the point (+x).
KeyOutline ovalOutline(double width, double ratio);     // ellipse
KeyOutline marquiseOutline(double width, double ratio); // two circular arcs, points at ±x
KeyOutline cushionOutline(double width, double ratio);  // superellipse of kCushionExponent
KeyOutline heartOutline(double width, double ratio);    // lobes at -x, straight top, point +x
// The outline of any cut faceted by modifiedBrilliantPlanes (not emerald or princess).
KeyOutline keyOutlineFor(GemCut cut, double width, double ratio);
constexpr double kCushionExponent = 3.0; // 2 would be an ellipse, large a rectangle
constexpr double kHeartLobe = 0.36;      // lobe radius / width
constexpr double kHeartSide = 2.0;       // radius of the sides from lobe to point / width

// Table, 8 stars, 8 bezels, 16 upper halves, 16 girdle facets, 16 lower halves, 8 mains
// [+ culet]. Adds to `problems` when the designed points would not fit (star tip above the table).
std::vector<FacetPlane> modifiedBrilliantPlanes(const KeyOutline& o, const GemDesc& gem,
                                                std::vector<std::string>& problems);

// Step cut: table, 3 crown rows, 8 girdle facets, 3 pavilion rows to a keel, on 8 sides
// (4 straight, 4 cut corners).
std::vector<FacetPlane> emeraldPlanes(const GemDesc& gem, std::vector<std::string>& problems);

// Princess: table, 4 bezels, 4 crown corners, 4 girdle sides, and per side a chevron against
// the girdle and two pairs of chevrons fanned from the corners to a pointed culet.
std::vector<FacetPlane> princessPlanes(const GemDesc& gem, std::vector<std::string>& problems);

// Emerald row angles (degrees): crown rows from the girdle up, pavilion rows from the girdle
// down; the middle row has the nominal angle.
std::array<double, 3> emeraldCrownAngles(double crownAngle);
std::array<double, 3> emeraldPavilionAngles(double pavilionAngle);

} // namespace gpm::gems
