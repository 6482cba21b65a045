// Oval, marquise, cushion and heart: 16-key-point outlines for the modified brilliant planes.
// Keys between fixed places are chosen as on the pear, halfway between even spacing along the
// outline and even turning of its normal (see pearOutline).
#include "sceneformat/gems/cuts.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace gpm::gems {
namespace fancy_outline {

struct CurvePoint {
    Vec3d p, n; // outline point and outward unit normal (y = 0)
};
// A smooth convex piece of outline, running the way the keys do (from +x towards +z), t in [0, 1].
using Curve = std::function<CurvePoint(double)>;

Vec3d flat(double x, double z) {
    return {x, 0, z};
}

// `count` keys strictly inside the piece: each halfway (in outline length) between the place of
// even spacing and the place of even normal turning.
std::vector<CurvePoint> balancedKeys(const Curve& c, int count) {
    constexpr int kSteps = 4096;
    std::vector<double> s(kSteps + 1, 0), turn(kSteps + 1, 0);
    CurvePoint prev = c(0);
    for (int i = 1; i <= kSteps; ++i) {
        CurvePoint cur = c(double(i) / kSteps);
        s[i] = s[i - 1] + length(cur.p - prev.p);
        turn[i] = turn[i - 1] + std::atan2(length(cross(prev.n, cur.n)), dot(prev.n, cur.n));
        prev = cur;
    }
    // Parameter t where the monotone table `v` reaches `target`, and `v` at a parameter.
    auto paramAt = [&](const std::vector<double>& v, double target) {
        int i = 1;
        while (i < kSteps && v[i] < target) ++i;
        double span = v[i] - v[i - 1], f = span > 0 ? (target - v[i - 1]) / span : 0;
        return (i - 1 + f) / kSteps;
    };
    auto valueAt = [&](const std::vector<double>& v, double t) {
        double x = t * kSteps;
        int i = std::min(kSteps - 1, int(x));
        return v[i] + (x - i) * (v[i + 1] - v[i]);
    };
    std::vector<CurvePoint> keys;
    for (int j = 1; j <= count; ++j) {
        double even = s[kSteps] * j / (count + 1);
        double turning = valueAt(s, paramAt(turn, turn[kSteps] * j / (count + 1)));
        keys.push_back(c(paramAt(s, 0.5 * (even + turning))));
    }
    return keys;
}

CurvePoint mirrorX(const CurvePoint& k) {
    return {flat(-k.p.x, k.p.z), flat(-k.n.x, k.n.z)};
}
CurvePoint mirrorZ(const CurvePoint& k) {
    return {flat(k.p.x, -k.p.z), flat(k.n.x, -k.n.z)};
}

// Keys 0-8 from +x round to -x; the culet under the centre, the pavilion depth set by the width.
KeyOutline assemble(const std::array<CurvePoint, 9>& half, double width) {
    KeyOutline o;
    for (int j = 0; j <= 8; ++j) {
        o.point[j] = half[j].p;
        o.normal[j] = half[j].n;
    }
    for (int j = 1; j <= 7; ++j) { // mirror image across the length axis
        CurvePoint m = mirrorZ(half[j]);
        o.point[16 - j] = m.p;
        o.normal[16 - j] = m.n;
    }
    o.insetScale.fill(1.0);
    o.culet = {0, 0, 0};
    o.halfWidth = width / 2;
    return o;
}

// Keys 0-4 on the quarter from +x to +z (keys 0 and 4 given), keys 4-8 their mirror image.
KeyOutline quarterSymmetric(const CurvePoint& k0, const CurvePoint& k4, const Curve& quarter,
                            double width) {
    std::array<CurvePoint, 9> half;
    half[0] = k0;
    half[4] = k4;
    std::vector<CurvePoint> mid = balancedKeys(quarter, 3);
    for (int j = 1; j <= 3; ++j) half[j] = mid[j - 1];
    for (int j = 0; j < 4; ++j) half[8 - j] = mirrorX(half[j]);
    return assemble(half, width);
}

// At a point the table corner goes this many times the crown inset in from the girdle, along
// the point's bisector: half again as far as the inner offset outline's corner (inset / sin of
// the half angle), so the bezels beside the point meet off the table's corner, as on the pear.
double pointInsetScale(double halfAngle) {
    return 1.5 / std::sin(halfAngle);
}

CurvePoint onCircle(double cx, double cz, double r, double angle) {
    Vec3d n = flat(std::cos(angle), std::sin(angle));
    return {flat(cx, cz) + n * r, n};
}

} // namespace fancy_outline

// An ellipse with semi-axes length/2 (x) and width/2 (z).
KeyOutline ovalOutline(double width, double ratio) {
    using namespace fancy_outline; // here only: a unity build shares the namespace
    const double a = ratio * width / 2, b = width / 2;
    Curve quarter = [a, b](double t) {
        double th = t * M_PI / 2;
        return CurvePoint{flat(a * std::cos(th), b * std::sin(th)),
                          normalize(flat(b * std::cos(th), a * std::sin(th)))};
    };
    return quarterSymmetric(quarter(0), quarter(1), quarter, width);
}

// Two circular arcs through the points (±length/2, 0) and the widest places (0, ±width/2).
KeyOutline marquiseOutline(double width, double ratio) {
    using namespace fancy_outline;
    const double h = ratio * width / 2, b = width / 2;
    const double c = (h * h - b * b) / (2 * b), r = b + c; // +z arc: centre (0, -c)
    const double a0 = std::atan2(c, h);                    // its normal's angle at the point
    Curve quarter = [=](double t) { return onCircle(0, -c, r, a0 + t * (M_PI / 2 - a0)); };
    KeyOutline o = quarterSymmetric({flat(h, 0), flat(1, 0)}, quarter(1), quarter, width);
    o.insetScale[0] = o.insetScale[8] = pointInsetScale(M_PI / 2 - a0);
    return o;
}

// A superellipse |x/a|^n + |z/b|^n = 1: a square or oblong with well rounded corners. Walked
// by polar angle (smooth, unlike the usual cos^(2/n) form at the axes).
KeyOutline cushionOutline(double width, double ratio) {
    using namespace fancy_outline;
    const double a = ratio * width / 2, b = width / 2, n = kCushionExponent;
    Curve quarter = [=](double t) {
        double th = t * M_PI / 2, cs = std::cos(th), sn = std::sin(th);
        double rho = std::pow(std::pow(cs / a, n) + std::pow(sn / b, n), -1 / n);
        double x = rho * cs, z = rho * sn;
        Vec3d nm = normalize(flat(std::pow(x / a, n - 1) / a, std::pow(z / b, n - 1) / b));
        return CurvePoint{flat(x, z), nm};
    };
    return quarterSymmetric(quarter(0), quarter(1), quarter, width);
}

// Two lobes of radius kHeartLobe·width whose far sides touch x = -length/2, sides of radius
// kHeartSide·width tangent to them meeting in the point at +x, and a straight top between the lobes
// (a convex stone cannot have the cleft; docs/gems.md).
KeyOutline heartOutline(double width, double ratio) {
    using namespace fancy_outline;
    const double h = ratio * width / 2, r = kHeartLobe * width, rs = kHeartSide * width;
    const double xc = -h + r, zc = width / 2 - r; // +z lobe centre
    // Side arc centre S: |S - P| = rs and |S - C| = rs - r, on the -z side of the chord P-C.
    const double dx = xc - h, dz = zc, d = std::hypot(dx, dz);
    const double along = (rs * rs - (rs - r) * (rs - r) + d * d) / (2 * d);
    const double across = std::sqrt(rs * rs - along * along);
    const double sx = h + along * dx / d - across * dz / d, sz = along * dz / d + across * dx / d;
    const double aP = std::atan2(-sz, h - sx);      // side arc normal at the point
    const double aT = std::atan2(zc - sz, xc - sx); // ... at the tangent point
    const double sideLen = rs * (aT - aP), lobeLen = r * (M_PI / 2 - aT);
    Curve toWidest = [=](double t) { // point to the widest place: side arc, then lobe
        double s = t * (sideLen + lobeLen);
        return s <= sideLen ? onCircle(sx, sz, rs, aP + s / rs)
                            : onCircle(xc, zc, r, aT + (s - sideLen) / r);
    };
    Curve lobeTop = [=](double t) { return onCircle(xc, zc, r, M_PI / 2 * (1 + t)); };
    std::array<CurvePoint, 9> half;
    half[0] = {flat(h, 0), flat(1, 0)};
    half[4] = toWidest(1);
    half[8] = {flat(-h, 0), flat(-1, 0)}; // the middle of the straight top
    std::vector<CurvePoint> front = balancedKeys(toWidest, 3), back = balancedKeys(lobeTop, 3);
    for (int j = 1; j <= 3; ++j) {
        half[j] = front[j - 1];
        half[4 + j] = back[j - 1];
    }
    KeyOutline o = assemble(half, width);
    o.insetScale[0] = pointInsetScale(M_PI / 2 - aP);
    return o;
}

KeyOutline keyOutlineFor(GemCut cut, double width, double ratio) {
    switch (cut) {
    case GemCut::Pear:
        return pearOutline(width, ratio);
    case GemCut::Oval:
        return ovalOutline(width, ratio);
    case GemCut::Marquise:
        return marquiseOutline(width, ratio);
    case GemCut::Cushion:
        return cushionOutline(width, ratio);
    case GemCut::Heart:
        return heartOutline(width, ratio);
    default:
        return roundOutline(width);
    }
}

} // namespace gpm::gems
