// Round brilliant and pear: one modified-brilliant construction on a 16-key-point outline.
// Every facet is a plane built from the designed points; the solid is their intersection.
#include "sceneformat/gems/cuts.h"

#include <cmath>
#include <cstdio>

namespace gpm::gems {
namespace {

const Vec3d kUp{0, 1, 0};

Vec3d atHeight(const Vec3d& p, double y) {
    return {p.x, y, p.z};
}

FacetPlane horizontal(double y, bool top, std::string kind, int corners) {
    return top ? FacetPlane{kUp, y, std::move(kind), corners}
               : FacetPlane{-kUp, -y, std::move(kind), corners};
}

std::string fmt(const char* f, double v) {
    char buf[160];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

} // namespace

KeyOutline roundOutline(double diameter) {
    KeyOutline o;
    double r = diameter / 2;
    for (int i = 0; i < 16; ++i) {
        double th = i * 22.5 * kDeg;
        o.normal[i] = {std::cos(th), 0, std::sin(th)};
        o.point[i] = o.normal[i] * r;
    }
    o.insetScale.fill(1.0);
    o.culet = {0, 0, 0};
    o.halfWidth = r;
    return o;
}

// Round end: a circle of radius width/2; sides: arcs of radius 3·width tangent to it, meeting
// in the point at +x. The box of the outline is centred on the origin, length along x.
KeyOutline pearOutline(double width, double ratio) {
    KeyOutline o;
    const double r = width / 2, len = ratio * width, d = len - r, rs = 3 * width;
    const double x0 = -len / 2 + r; // circle centre
    // Side arc centre (xs, zs) for the +z side: |C - O| = rs - r, |C - P| = rs.
    const double xs = (d * d - 2 * rs * r + r * r) / (2 * d);
    const double zs = -std::sqrt((rs - r) * (rs - r) - xs * xs);
    const double tpx = -xs / (rs - r) * r, tpz = -zs / (rs - r) * r; // tangent point
    const double betaT = std::atan2(tpz, tpx);
    const double alphaP = std::atan2(-zs, d - xs), alphaT = std::atan2(tpz - zs, tpx - xs);
    auto set = [&](int i, double px, double pz, double nx, double nz) {
        o.point[i] = {x0 + px, 0, pz};
        o.normal[i] = {nx, 0, nz};
    };
    set(0, d, 0, 1, 0);
    // Keys 1-3 between the point and the widest place: halfway between even spacing along the
    // outline and even turning of its normal. Even spacing alone leaves the mains beside the
    // point nearly parallel to its sides (sliver facets there); even turning alone crowds the
    // keys toward the widest place.
    const double bigLen = rs * (alphaT - alphaP), smallLen = r * (M_PI / 2 - betaT);
    auto arcAt = [&](double phi) { // outline length from the point to normal angle phi
        return phi <= alphaT ? rs * (phi - alphaP) : bigLen + r * (phi - betaT);
    };
    for (int j = 1; j <= 3; ++j) {
        double even = (bigLen + smallLen) * j / 4;
        double turning = arcAt(alphaP + (M_PI / 2 - alphaP) * j / 4);
        double s = 0.5 * (even + turning);
        if (s <= bigLen) {
            double a = alphaP + s / rs;
            set(j, xs + rs * std::cos(a), zs + rs * std::sin(a), std::cos(a), std::sin(a));
        } else {
            double b = betaT + (s - bigLen) / r;
            set(j, r * std::cos(b), r * std::sin(b), std::cos(b), std::sin(b));
        }
    }
    for (int j = 4; j <= 8; ++j) {
        double b = (90 + 22.5 * (j - 4)) * kDeg;
        set(j, r * std::cos(b), r * std::sin(b), std::cos(b), std::sin(b));
    }
    for (int j = 1; j <= 7; ++j) { // mirror image across the length axis
        o.point[16 - j] = {o.point[j].x, 0, -o.point[j].z};
        o.normal[16 - j] = {o.normal[j].x, 0, -o.normal[j].z};
    }
    o.insetScale.fill(1.0);
    o.insetScale[0] = d / r;
    o.culet = {x0, 0, 0};
    o.halfWidth = r;
    return o;
}

std::vector<FacetPlane> modifiedBrilliantPlanes(const KeyOutline& o, const GemDesc& gem,
                                                std::vector<std::string>& problems) {
    const GemProportions& pr = gem.proportions;
    const double w = gem.diameter;
    const double c = pr.crownAngle * kDeg, p = pr.pavilionAngle * kDeg;
    const double yT = pr.girdle * w / 2, yB = -yT;
    const double inset = (1 - pr.table) * w / 2;    // girdle to table edge, horizontally
    const double yTable = yT + inset * std::tan(c); // crown height from the bezels
    const double apex = o.halfWidth * std::tan(p);  // pointed pavilion depth
    const Vec3d inside = o.culet;

    std::vector<FacetPlane> planes;
    planes.push_back(horizontal(yTable, true, "table", 8));
    std::array<FacetPlane, 16> bezel, mainP;
    std::array<Vec3d, 8> corner;
    for (int k = 0; k < 8; ++k) {
        int m = 2 * k;
        Vec3d n = o.normal[m];
        double ck = std::atan(std::tan(c) / o.insetScale[m]);
        Vec3d nb = n * std::sin(ck) + kUp * std::cos(ck);
        bezel[k] = {nb, dot(nb, atHeight(o.point[m], yT)), "bezel", 4};
        corner[k] = atHeight(o.point[m] - n * (inset * o.insetScale[m]), yTable);
        Vec3d g = atHeight(o.point[m], yB), q = atHeight(o.culet, yB - apex);
        mainP[k] =
            planeThrough(g, g + cross(n, kUp), q, inside, "pavilion_main", pr.culet > 0 ? 5 : 4);
    }
    const FacetPlane lowerTips = horizontal(yB - pr.lowerHalf * apex, true, "", 0);
    // Round brilliant (radius 1): the table edge at the star's azimuth is at cos(22.5°)·table/2
    // and the star tip `star` of the way from there to the girdle, on the bezel ridge, which
    // meets the table plane at radius table/2 / cos(22.5°) and the girdle at 1 / cos(22.5°).
    const double cos22 = std::cos(22.5 * kDeg);
    const double edge = cos22 * pr.table, tipR = edge + pr.star * (1 - edge);
    const double ridgeTable = pr.table / cos22, ridgeGirdle = 1 / cos22;
    const double starLevel = (tipR - ridgeTable) / (ridgeGirdle - ridgeTable);
    if (starLevel <= 1e-3) {
        double minStar = (ridgeTable - edge) / (1 - edge);
        problems.push_back(fmt("proportions.star: %g is too short for this table: the star tips "
                               "would rise above the table (needs more than ",
                               pr.star) +
                           fmt("%.3f)", minStar));
        return {};
    }
    for (int k = 0; k < 8; ++k) {
        int k2 = (k + 1) % 8, m = 2 * k, h = 2 * k + 1, m2 = (2 * k + 2) % 16;
        // Star tip on the bezel ridge, as high between the table and the girdle as on the
        // round brilliant with this table and star length (so `star` means the same on both).
        FacetPlane tipLevel = horizontal(yTable - starLevel * (yTable - yT), true, "", 0);
        Vec3d tip, low;
        if (!intersect3(bezel[k], bezel[k2], tipLevel, tip) ||
            !intersect3(mainP[k], mainP[k2], lowerTips, low)) {
            problems.push_back("the stone does not close: facet ridges are parallel");
            return {};
        }
        planes.push_back(planeThrough(corner[k], corner[k2], tip, inside, "star", 3));
        Vec3d gm = atHeight(o.point[m], yT), gh = atHeight(o.point[h], yT),
              gm2 = atHeight(o.point[m2], yT);
        planes.push_back(planeThrough(tip, gm, gh, inside, "upper_half", 3));
        planes.push_back(planeThrough(tip, gh, gm2, inside, "upper_half", 3));
        Vec3d bm = atHeight(o.point[m], yB), bh = atHeight(o.point[h], yB),
              bm2 = atHeight(o.point[m2], yB);
        planes.push_back(planeThrough(bm, bh, low, inside, "lower_half", 3));
        planes.push_back(planeThrough(bh, bm2, low, inside, "lower_half", 3));
    }
    for (int k = 0; k < 8; ++k) planes.push_back(bezel[k]);
    for (int i = 0; i < 16; ++i) {
        Vec3d a = o.point[i], b = o.point[(i + 1) % 16];
        planes.push_back(
            planeThrough(atHeight(a, yT), atHeight(b, yT), atHeight(a, yB), inside, "girdle", 4));
    }
    for (int k = 0; k < 8; ++k) planes.push_back(mainP[k]);
    if (pr.culet > 0)
        planes.push_back(horizontal(yB - apex + pr.culet * w / 2 * std::tan(p), false, "culet", 8));
    return planes;
}

} // namespace gpm::gems
