// Emerald (step) cut: horizontal step lines that are the outline shrunk toward the keel segment
// (keel ⊕ λ·square-with-cut-corners), so every row keeps all 8 sides down to the keel.
#include "sceneformat/gems/cuts.h"

#include <cmath>

namespace gpm::gems {
namespace {
constexpr double kCrownStep = 8.0, kPavilionStep = 6.0; // degrees between rows
} // namespace

std::array<double, 3> emeraldCrownAngles(double c) {
    return {c + kCrownStep, c, c - kCrownStep};
}
std::array<double, 3> emeraldPavilionAngles(double p) {
    return {p + kPavilionStep, p, p - kPavilionStep};
}

std::vector<FacetPlane> emeraldPlanes(const GemDesc& gem, std::vector<std::string>& problems) {
    const GemProportions& pr = gem.proportions;
    const double w = gem.diameter, len = gem.ratio * w, keel = (len - w) / 2;
    const double leg = pr.corner * w;
    const double yT = pr.girdle * w / 2, yB = -yT;
    const double s = std::sqrt(0.5);
    // The 8 sides counter-clockwise from +x (odd = cut corners) and the support of the
    // width-by-width octagon O' along each.
    const std::array<Vec3d, 8> n = {Vec3d{1, 0, 0}, {s, 0, s},   {0, 0, 1},  {-s, 0, s},
                                    {-1, 0, 0},     {-s, 0, -s}, {0, 0, -1}, {s, 0, -s}};
    auto support = [&](int j, double lambda) {
        double h = (j % 2) ? (w - leg) * s : w / 2;
        return keel * std::abs(n[j].x) + lambda * h;
    };
    auto linePoint = [&](int j, double lambda, double y) {
        Vec3d p = n[j] * support(j, lambda);
        return Vec3d{p.x, y, p.z};
    };
    const Vec3d inside{0, 0, 0}, up{0, 1, 0};
    auto rowPlane = [&](int j, double l0, double y0, double l1, double y1, std::string kind,
                        int corners) {
        Vec3d a = linePoint(j, l0, y0), b = a + cross(n[j], up), c = linePoint(j, l1, y1);
        return planeThrough(a, b, c, inside, std::move(kind), corners);
    };

    std::vector<FacetPlane> planes;
    auto crown = emeraldCrownAngles(pr.crownAngle), pav = emeraldPavilionAngles(pr.pavilionAngle);
    // Crown: scale 1 at the girdle to `table` at the table, three equal steps.
    double l0 = 1, y0 = yT;
    for (int i = 0; i < 3; ++i) {
        double l1 = 1 - (i + 1) * (1 - pr.table) / 3;
        double y1 = y0 + (l0 - l1) * w / 2 * std::tan(crown[i] * kDeg);
        for (int j = 0; j < 8; ++j)
            planes.push_back(
                rowPlane(j, l0, y0, l1, y1,
                         (j % 2 ? "crown_corner_" : "crown_step_") + std::to_string(i + 1), 4));
        l0 = l1;
        y0 = y1;
    }
    planes.push_back({up, y0, "table", 8});
    for (int j = 0; j < 8; ++j)
        planes.push_back({n[j], support(j, 1), j % 2 ? "girdle_corner" : "girdle", 4});
    // Pavilion: scale 1 at the girdle to 0 (the keel) in three equal steps.
    l0 = 1;
    y0 = yB;
    for (int i = 0; i < 3; ++i) {
        double l1 = 1 - (i + 1) / 3.0;
        double y1 = y0 - (l0 - l1) * w / 2 * std::tan(pav[i] * kDeg);
        for (int j = 0; j < 8; ++j) {
            // The last row ends in the keel: a trapezoid on the long sides, triangles elsewhere.
            int corners = (i < 2 || j == 2 || j == 6) ? 4 : 3;
            planes.push_back(rowPlane(
                j, l0, y0, l1, y1,
                (j % 2 ? "pavilion_corner_" : "pavilion_step_") + std::to_string(i + 1), corners));
        }
        l0 = l1;
        y0 = y1;
    }
    (void)problems; // every proportion in range gives a closed step cut (rows stay convex)
    return planes;
}

} // namespace gpm::gems
