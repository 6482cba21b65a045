// Princess: a square (or slightly oblong) brilliant with straight sides and sharp corners. A
// 16-key outline cannot carry straight sides (a bezel holding a side would hold the upper halves
// beside it too), so the princess has its own planes: a crown of bezels and corner facets, and a
// chevron pavilion fanned from the corners to a pointed culet.
#include "sceneformat/gems/cuts.h"

#include <cmath>

namespace gpm::gems {
namespace princess_planes {

constexpr double kChevronStep = 5.0; // degrees between the chevron rows' centre-line slopes
constexpr double kTableCorner = 0.2; // crown corner facet's leg on the table, share of the table

} // namespace princess_planes

std::vector<FacetPlane> princessPlanes(const GemDesc& gem, std::vector<std::string>& problems) {
    using namespace princess_planes;
    const GemProportions& pr = gem.proportions;
    const double w = gem.diameter, c = pr.crownAngle * kDeg, p = pr.pavilionAngle * kDeg;
    const double half[4] = {gem.ratio * w / 2, w / 2, gem.ratio * w / 2, w / 2};
    const Vec3d n[4] = {{1, 0, 0}, {0, 0, 1}, {-1, 0, 0}, {0, 0, -1}};
    const Vec3d up{0, 1, 0}, inside{0, 0, 0};
    const double yT = pr.girdle * w / 2, yB = -yT;
    const double inset = (1 - pr.table) * w / 2, yTable = yT + inset * std::tan(c);
    const double depth = w / 2 * std::tan(p); // the square's pavilion angle on the width
    const Vec3d culet{0, yB - depth, 0};
    // Corner k between side k and side k+1, at height y, pulled in by `in` on both sides.
    auto corner = [&](int k, double y, double in) {
        int k2 = (k + 1) % 4;
        Vec3d h = n[k] * (half[k] - in) + n[k2] * (half[k2] - in);
        return Vec3d{h.x, y, h.z};
    };

    std::vector<FacetPlane> planes;
    planes.push_back({up, yTable, "table", 8});
    for (int k = 0; k < 4; ++k) {
        Vec3d nb = n[k] * std::sin(c) + up * std::cos(c);
        planes.push_back({nb, dot(nb, n[k] * half[k] + up * yT), "bezel", 4});
        planes.push_back({n[k], half[k], "girdle", 4});
    }
    // Crown corners: from the girdle corner up to a cut across the table's corner.
    const double leg = kTableCorner * pr.table * w;
    for (int k = 0; k < 4; ++k) {
        int k2 = (k + 1) % 4;
        Vec3d t = corner(k, yTable, inset);
        planes.push_back(planeThrough(corner(k, yT, 0), t - n[k] * leg, t - n[k2] * leg, inside,
                                      "crown_corner", 3));
    }
    // Pavilion: on each side's centre line, points a third and two thirds of the way to the
    // culet, their depths split as tan(p + 5°) : tan p : tan(p - 5°) (steepest at the girdle, so
    // the pavilion stays convex). Chevron 1 holds the girdle side; chevrons 2 and 3 are fans
    // from the side's two corners, whose ridges make the nested V's of a princess pavilion.
    const double t1 = std::tan(p + kChevronStep * kDeg), t2 = std::tan(p),
                 t3 = std::tan(p - kChevronStep * kDeg);
    const double g1 = t1 / (t1 + t2 + t3), g2 = (t1 + t2) / (t1 + t2 + t3);
    for (int k = 0; k < 4; ++k) {
        Vec3d a = corner((k + 3) % 4, yB, 0), b = corner(k, yB, 0);
        Vec3d m = n[k] * half[k];
        Vec3d v1 = m * (2.0 / 3) + up * (yB - g1 * depth);
        Vec3d v2 = m * (1.0 / 3) + up * (yB - g2 * depth);
        planes.push_back(planeThrough(a, b, v1, inside, "pavilion_chevron_1", 3));
        for (const Vec3d& g : {a, b}) {
            planes.push_back(planeThrough(g, v1, v2, inside, "pavilion_chevron_2", 3));
            planes.push_back(planeThrough(g, v2, culet, inside, "pavilion_chevron_3", 3));
        }
    }
    (void)problems; // in-range proportions keep the rows convex (the tests sweep the box)
    return planes;
}

} // namespace gpm::gems
