// Extended Graham scan around the pivot C (4.4) and the angular-sector point test (4.5.1).
#include "engine/grouping/boundary.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace gpm {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPiD = 3.141592653589793238463;

struct P2 {
    double x, y;
};
inline double cross2(P2 a, P2 b) {
    return a.x * b.y - a.y * b.x;
}
inline P2 sub(P2 a, P2 b) {
    return {a.x - b.x, a.y - b.y};
}
// A monotone function of the polar angle of (x, y) over [0, 2π), with values in [0, 4): the
// boundary's sector search compares these instead of atan2 angles (several times cheaper).
template <typename T> inline T pseudoAngle(T x, T y) {
    T ax = std::abs(x), ay = std::abs(y), s = ax + ay;
    if (!(s > 0)) return 0;
    T t = ay / s;
    if (y >= 0) return x >= 0 ? t : 2 - t;
    return x < 0 ? 2 + t : 4 - t;
}
inline double wrapAngle(double a) {
    // fmod is exact, so it returns any |a| < 2π unchanged: only larger angles need the call (a
    // slow one; atan2's angles and their differences never do).
    if (!(std::abs(a) < kTwoPi)) a = std::fmod(a, kTwoPi);
    if (a < 0) a += kTwoPi;
    if (a >= kTwoPi) a = 0;
    return a;
}

// A normal when the caller has none: the plane through C, the farthest photon and the photon
// farthest off that line; any perpendicular if the photons are collinear.
Vec3f fitNormal(std::span<const Vec3f> pts, const Vec3f& c) {
    Vec3f far = c;
    float best = -1;
    for (auto& p : pts)
        if (float d = lengthSquared(p - c); d > best) best = d, far = p;
    Vec3f a = far - c, n{0, 0, 0};
    float bestC = 0;
    for (auto& p : pts) {
        Vec3f cr = cross(a, p - c);
        if (float l = lengthSquared(cr); l > bestC) bestC = l, n = cr;
    }
    if (bestC > 0) return normalize(n);
    if (lengthSquared(a) > 0) return Frame(normalize(a)).s;
    return {0, 0, 1};
}
} // namespace

GroupBoundary GroupBoundary::build(std::span<const Vec3f> points, const Vec3f& normal, float m,
                                   Window windowKind) {
    GroupBoundary b;
    const size_t n = points.size();
    if (n == 0) return b;

    // Pivot C: the photon nearest the centroid ("the physical core position", 4.4).
    Vec3d centroid{0, 0, 0};
    for (auto& p : points) centroid += Vec3d(p);
    centroid /= double(n);
    double bestD = INFINITY;
    for (size_t i = 0; i < n; ++i) {
        double d = lengthSquared(Vec3d(points[i]) - centroid);
        if (d < bestD) bestD = d, b.m_pivot = uint32_t(i);
    }
    const Vec3f c = points[b.m_pivot];
    float nl = length(normal);
    Vec3f nn = (std::isfinite(nl) && nl > 0.5f && nl < 1.5f) ? normal / nl : fitNormal(points, c);
    Frame f(nn);
    b.m_plane = {c, f.s, f.t, nn};
    b.m_eps = 1e-6f * (1.0f + maxComponent(vabs(c)));

    std::vector<P2> q(n);
    double rmax = 0;
    for (size_t i = 0; i < n; ++i) {
        Vec2f p = b.m_plane.project(points[i]);
        q[i] = {p.x, p.y};
        rmax = std::max(rmax, std::sqrt(q[i].x * q[i].x + q[i].y * q[i].y));
    }
    const double eps = b.m_eps;
    if (rmax <= eps) { // coincident: a disk of the tolerance radius (almost never hit)
        b.m_kind = Kind::Disk;
        b.m_halfWidth = float(eps);
        return b;
    }

    // Collinear (minor/major standard deviation below 1e-3): a strip one photon spacing wide.
    double mx = 0, my = 0;
    for (auto& p : q) mx += p.x, my += p.y;
    mx /= double(n), my /= double(n);
    double sxx = 0, sxy = 0, syy = 0;
    for (auto& p : q) {
        double dx = p.x - mx, dy = p.y - my;
        sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
    }
    double tr = sxx + syy, det = sxx * syy - sxy * sxy;
    double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
    double l1 = tr / 2 + disc, l2 = std::max(0.0, tr / 2 - disc);
    auto makeStrip = [&]() {
        // Major eigenvector of the 2x2 covariance: the better conditioned of the two forms.
        P2 e1{l1 - syy, sxy}, e2{sxy, l1 - sxx};
        P2 e = std::hypot(e1.x, e1.y) >= std::hypot(e2.x, e2.y) ? e1 : e2;
        if (std::abs(e.x) + std::abs(e.y) < 1e-300) e = sxx >= syy ? P2{1, 0} : P2{0, 1};
        double el = std::hypot(e.x, e.y);
        e = {e.x / el, e.y / el};
        double tmin = INFINITY, tmax = -INFINITY, perp = 0;
        for (auto& p : q) {
            P2 d{p.x - mx, p.y - my};
            double t = d.x * e.x + d.y * e.y;
            tmin = std::min(tmin, t), tmax = std::max(tmax, t);
            perp = std::max(perp, std::abs(cross2(e, d)));
        }
        b.m_kind = Kind::Strip;
        b.m_a = {float(mx + e.x * tmin), float(my + e.y * tmin)};
        b.m_b = {float(mx + e.x * tmax), float(my + e.y * tmax)};
        double spacing = (tmax - tmin) / double(std::max<size_t>(1, n - 1));
        b.m_halfWidth = float(std::max({perp, 0.5 * spacing, eps}));
    };
    if (l2 <= 1e-6 * l1) {
        makeStrip();
        return b;
    }

    // Photons other than C (and those on top of C), sorted by polar angle; at equal angles the
    // farther first, so a ray of photons is represented by its outermost one.
    struct Item {
        double phi, r;
        uint32_t i;
    };
    std::vector<Item> items;
    items.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        double r = std::sqrt(q[i].x * q[i].x + q[i].y * q[i].y);
        if (i == b.m_pivot || r <= eps) continue;
        items.push_back({wrapAngle(std::atan2(q[i].y, q[i].x)), r, uint32_t(i)});
    }
    if (items.size() < 2) {
        makeStrip();
        return b;
    }
    std::sort(items.begin(), items.end(), [](const Item& a, const Item& c2) {
        return a.phi != c2.phi ? a.phi < c2.phi : (a.r != c2.r ? a.r > c2.r : a.i < c2.i);
    });
    // V1: the farthest photon (on the convex hull, so a safe start for the scan).
    size_t v1 = 0;
    for (size_t k = 1; k < items.size(); ++k)
        if (items[k].r > items[v1].r) v1 = k;
    std::rotate(items.begin(), items.begin() + long(v1), items.end());
    const size_t K = items.size();
    const double phi0 = items[0].phi;
    std::vector<double> rel(K);
    for (size_t k = 0; k < K; ++k) rel[k] = k == 0 ? 0.0 : wrapAngle(items[k].phi - phi0);
    for (size_t k = 1; k < K; ++k) rel[k] = std::max(rel[k], rel[k - 1]); // guard fp wrap

    // Δφ = 2πm/(N-1); a wedge of π or more can never be closed by one edge, so cap it below π.
    double widen = windowKind == Window::Poisson ? std::max(1.0, std::log(double(n - 1))) : 1.0;
    const double window = std::min(kTwoPi * double(m) * widen / double(n - 1), kPiD * (1 - 1e-9));
    b.m_window = float(window);
    auto pt = [&](size_t k) { return q[items[k].i]; };
    std::vector<long> st; // indices into items; -1 = the loop goes back to C
    st.reserve(K + 8);
    st.push_back(0);
    size_t chainStart = 0;
    auto popConcave = [&](size_t k, double relK) {
        P2 pk = pt(k);
        while (st.size() - chainStart >= 2) {
            long s = st[st.size() - 2], t = st.back();
            if (relK - rel[size_t(s)] >= kPiD) break; // keep every edge's wedge below π
            if (cross2(sub(pt(size_t(t)), pt(size_t(s))), sub(pk, pt(size_t(t)))) > 0) break;
            st.pop_back();
        }
    };
    for (size_t k = 1; k < K; ++k) {
        if (rel[k] - rel[k - 1] > window) { // no photon within Δφ: concave edges via C
            st.push_back(-1);
            chainStart = st.size();
            st.push_back(long(k));
            continue;
        }
        popConcave(k, rel[k]);
        st.push_back(long(k));
    }
    if (kTwoPi - rel[K - 1] > window)
        st.push_back(-1);
    else
        popConcave(0, kTwoPi);

    for (size_t s = 0; s < st.size(); ++s) {
        if (st[s] < 0) continue;
        size_t k = size_t(st[s]);
        P2 p = pt(k);
        // Real angles here; pseudo-angles below.
        b.m_v.push_back({float(rel[k]), float(p.x), float(p.y), st[(s + 1) % st.size()] >= 0});
    }
    if (b.m_v.size() < 2) {
        b.m_v.clear();
        makeStrip();
        return b;
    }
    b.m_angle0 = float(phi0);
    b.m_cos0 = float(std::cos(phi0)), b.m_sin0 = float(std::sin(phi0));
    // The vertices' pseudo-angles, from their coordinates rotated the way contains2d rotates a
    // query (V1 at exactly 0; kept non-decreasing against rounding).
    for (size_t i = 0; i < b.m_v.size(); ++i) {
        Vert& v = b.m_v[i];
        float x = v.x * b.m_cos0 + v.y * b.m_sin0, y = -v.x * b.m_sin0 + v.y * b.m_cos0;
        float pa = i == 0 ? 0.0f : pseudoAngle(x, y);
        if (i > 0 && v.angle < 1e-6f) pa = 0; // a vertex at V1's own angle
        v.angle = i == 0 ? 0.0f : std::max(pa, b.m_v[i - 1].angle);
    }
    // About two bins per vertex (a power of two, at most 4096); none for a short loop, whose
    // sector lookup starts where a uniform spread of angles would put it (the bins' array was a
    // second cache miss per test, and most groups have a few dozen vertices).
    if (b.m_v.size() <= kDirectSectors) {
        b.m_kind = Kind::Polygon;
        return b;
    }
    size_t bins = 1;
    while (bins < 2 * b.m_v.size() && bins < 4096) bins *= 2;
    b.m_bins.resize(bins);
    const float binScale = float(bins) / 4.0f;
    size_t last = 0;
    for (size_t k = 0; k < bins; ++k) {
        float start = float(k) / binScale;
        while (last + 1 < b.m_v.size() && b.m_v[last + 1].angle <= start) ++last;
        b.m_bins[k] = uint32_t(last);
    }
    b.m_kind = Kind::Polygon;
    return b;
}

size_t GroupBoundary::sectorOf(Vec2f q) const {
    const float rel = pseudoAngle(q.x * m_cos0 + q.y * m_sin0, -q.x * m_sin0 + q.y * m_cos0);
    const size_t n = m_v.size(), bins = m_bins.size();
    size_t i = bins ? m_bins[std::min(size_t(rel * (float(bins) * 0.25f)), bins - 1)]
                    : std::min(size_t(rel * (float(n) * 0.25f)), n - 1);
    while (i + 1 < n && m_v[i + 1].angle <= rel) ++i;
    while (i > 0 && m_v[i].angle > rel) --i; // rounding of the bin index
    return i;
}

bool GroupBoundary::contains2d(Vec2f q) const {
    switch (m_kind) {
    case Kind::Empty:
        return false;
    case Kind::Disk:
        return q.x * q.x + q.y * q.y <= m_halfWidth * m_halfWidth;
    case Kind::Strip: {
        Vec2f d = m_b - m_a;
        float l = std::sqrt(dot(d, d));
        Vec2f e = l > 0 ? d * (1.0f / l) : Vec2f(1, 0);
        Vec2f w = q - m_a;
        float t = dot(w, e), s = cross(e, w);
        return t >= -m_halfWidth && t <= l + m_halfWidth && std::abs(s) <= m_halfWidth;
    }
    case Kind::Polygon:
        break;
    }
    // a. the query is projected (by the caller); b. its polar angle relative to V1;
    // c. the sector [V_i, V_i+1) holding it; d. inside the triangle (C, V_i, V_i+1) if it lies
    // on C's side of the edge; e. no edge (a gap) means outside.
    float r2 = q.x * q.x + q.y * q.y;
    if (r2 <= m_eps * m_eps) return true; // C itself
    // The sector: the last vertex with angle <= q's (vertex 0 is at 0).
    const size_t n = m_v.size(), i = sectorOf(q);
    const Vec2f a = m_v[i].p(), bb = m_v[i + 1 < n ? i + 1 : 0].p();
    if (!m_v[i].edge) {
        // A gap is outside, except on its two concave edges C-V_i and C-V_i+1 themselves (a
        // vertex photon whose angle rounds into the neighbouring gap must still be inside).
        auto onSegment = [&](Vec2f v) {
            float vv = dot(v, v);
            float t = vv > 0 ? std::clamp(dot(q, v) / vv, 0.0f, 1.0f) : 0.0f;
            Vec2f d = q - v * t;
            float tol = 1e-5f * std::sqrt(vv) + m_eps;
            return dot(d, d) <= tol * tol;
        };
        return onSegment(a) || onSegment(bb);
    }
    Vec2f e = bb - a;
    const float c = cross(e, q - a);
    if (c >= 0) return true;
    // Outside the edge's line by at most the tolerance: inside only if that near the edge
    // itself. A sliver sector (two vertices at almost one angle) has an almost radial edge whose
    // line runs on far beyond it inside the sector, so the line alone would hold points far out.
    const float ee = dot(e, e), el = std::sqrt(ee);
    const float tol = edgeTolerance();
    if (-c > tol * el) return false;
    const float t = ee > 0 ? std::clamp(dot(q - a, e) / ee, 0.0f, 1.0f) : 0.0f;
    const Vec2f d = q - a - e * t;
    return dot(d, d) <= tol * tol;
}

std::vector<Vec2f> GroupBoundary::outline() const {
    std::vector<Vec2f> loop;
    switch (m_kind) {
    case Kind::Empty:
        break;
    case Kind::Disk:
        for (int k = 0; k < 16; ++k) {
            float a = 2 * kPi * float(k) / 16;
            loop.push_back({m_halfWidth * std::cos(a), m_halfWidth * std::sin(a)});
        }
        break;
    case Kind::Strip: {
        Vec2f d = m_b - m_a;
        float l = std::sqrt(dot(d, d));
        Vec2f e = l > 0 ? d * (1.0f / l) : Vec2f(1, 0), p(-e.y, e.x);
        float w = m_halfWidth;
        Vec2f a0 = m_a - e * w, b0 = m_b + e * w;
        loop = {a0 - p * w, b0 - p * w, b0 + p * w, a0 + p * w};
        break;
    }
    case Kind::Polygon:
        for (const Vert& v : m_v) {
            loop.push_back(v.p());
            if (!v.edge) loop.push_back({0, 0});
        }
        break;
    }
    return loop;
}

bool GroupBoundary::containsDisk2d(Vec2f q, float r) const {
    if (!contains2d(q)) return false;
    const float r2 = r * r;
    auto clear = [&](Vec2f a, Vec2f b) { // segment a-b at least r from q
        Vec2f e = b - a, w = q - a;
        float ee = dot(e, e);
        float t = ee > 0 ? std::clamp(dot(w, e) / ee, 0.0f, 1.0f) : 0.0f;
        Vec2f d = w - e * t;
        return dot(d, d) >= r2;
    };
    switch (m_kind) {
    case Kind::Polygon: {
        const size_t n = m_v.size();
        for (size_t i = 0; i < n; ++i) {
            Vec2f a = m_v[i].p(), b = m_v[i + 1 < n ? i + 1 : 0].p();
            if (m_v[i].edge ? !clear(a, b) : (!clear(a, {0, 0}) || !clear({0, 0}, b))) return false;
        }
        return true;
    }
    default: { // strips and disks: their outline
        std::vector<Vec2f> loop = outline();
        for (size_t i = 0; i < loop.size(); ++i)
            if (!clear(loop[i], loop[(i + 1) % loop.size()])) return false;
        return true;
    }
    }
}

namespace {
// One edge a-b (relative to the disk's centre, in units of its radius) of the signed-triangle
// decomposition: returns its triangle's kernel mass minus its angle (times 2π), and the edge's
// crossing of the ray from the centre along +x (for the winding number).
struct EdgeMass {
    double massMinusAngle = 0;
    int crossing = 0;
};
EdgeMass edgeMass(Vec2f a, Vec2f b, const GroupBoundary::RadialPoly& k, bool wantCrossing) {
    EdgeMass m;
    const double ax = a.x, ay = a.y, bx = b.x, by = b.y;
    // The winding number's crossing (half-open rule, so a vertex on the ray counts once). The
    // crossing's x, times (ay - by), is ay bx - ax by: its sign needs no division.
    if (wantCrossing && (ay <= 0) != (by <= 0)) {
        const double xd = ay * bx - ax * by;
        if ((ay > by) ? xd > 0 : xd < 0) m.crossing = by > ay ? 1 : -1;
    }
    // Wholly outside the disk's bounding square (exact float comparisons): clear of the disk,
    // as the test below would find, without its double arithmetic (most culled edges end here).
    if (std::min(a.x, b.x) > 1 || std::max(a.x, b.x) < -1 || std::min(a.y, b.y) > 1 ||
        std::max(a.y, b.y) < -1)
        return m;
    const double dx = bx - ax, dy = by - ay;
    const double L2 = dx * dx + dy * dy;
    if (!(L2 > 0)) return m;
    // Distance from the centre to the segment: an edge clear of the unit disk adds its angle
    // only. Tested without a division: the nearest point is a (a·d >= 0), b (-a·d >= |d|²) or the
    // foot of the perpendicular, at distance² |a|² - (a·d)² / |d|².
    const double ad = ax * dx + ay * dy, aa = ax * ax + ay * ay;
    if (ad >= 0 ? aa >= 1.0 : (-ad >= L2 ? bx * bx + by * by >= 1.0 : aa * L2 - ad * ad >= L2))
        return m;
    const double invL = 1.0 / std::sqrt(L2), L = L2 * invL, ex = dx * invL, ey = dy * invL;
    // Along the edge's line: s from the foot of the perpendicular, h the signed distance (h > 0
    // when the triangle (0, a, b) is counter-clockwise). Over a sector the kernel's mass is
    // (1/2π) ∫ P(ρmax²) dθ with P(X) = ∫_0^X Q; inside the disk ρ² = h² + s² and dθ = h ds / ρ²,
    // so the edge adds h ∫ R(h² + s²) ds with R(X) = P(X) / X = c0 + c1 X / 2 + c2 X² / 3.
    const double sa = ax * ex + ay * ey, sb = sa + L;
    const double h = ax * ey - ay * ex;
    const double w = std::sqrt(std::max(0.0, 1.0 - h * h));
    const double s1 = std::max(sa, -w), s2 = std::min(sb, w);
    const double h2 = h * h, r0 = k.c0, r1 = k.c1 / 2, r2 = k.c2 / 3;
    const double A = r0 + r1 * h2 + r2 * h2 * h2, B = r1 + 2 * r2 * h2, C = r2;
    auto F = [&](double s) {
        const double s2 = s * s;
        return s * (A + s2 * (B / 3 + s2 * C / 5));
    };
    // Inside the disk the triangle's mass replaces its angle; outside it the kernel's whole radial
    // mass (P(1) = 1) per unit angle is the angle itself, so only [s1, s2] differs from it.
    // The angle [s1, s2] subtends: the points are s e - h n in the edge's frame (e, n).
    // The angle in float (atan2f): its rounding (~1e-7 rad) is far below any share that matters,
    // and libm's double atan2 costs a large part of the exact shares' time.
    if (s2 > s1)
        m.massMinusAngle =
            h * (F(s2) - F(s1)) - double(std::atan2(float(h * (s2 - s1)), float(s1 * s2 + h2)));
    return m;
}
} // namespace

double GroupBoundary::kernelMass2d(Vec2f q, float r, const RadialPoly& k, bool qInside) const {
    if (m_kind == Kind::Empty || !(r > 0)) return 0.0;
    const float inv = 1.0f / r;
    double sum = 0;
    int winding = 0;
    bool crossings = !qInside; // else the winding number is known: 1
    auto edge = [&](Vec2f a, Vec2f b) {
        EdgeMass e = edgeMass((a - q) * inv, (b - q) * inv, k, crossings);
        sum += e.massMinusAngle;
        winding += e.crossing;
    };
    if (m_kind == Kind::Polygon) {
        const size_t n = m_v.size();
        auto sector = [&](size_t i) {
            const Vec2f a = m_v[i].p(), b = m_v[i + 1 < n ? i + 1 : 0].p();
            if (m_v[i].edge) {
                edge(a, b);
            } else { // the loop goes back to C
                edge(a, {0, 0});
                edge({0, 0}, b);
            }
        };
        const float qq = dot(q, q);
        size_t s0 = 0, s1 = 0;
        bool cull = qq > r * r * 1.0001f && n >= 8;
        if (cull) {
            // C outside the disk: only the sectors (C, V_i, V_i+1) overlapping the disk's angular
            // range seen from C can hold an edge crossing it (one more each side against the
            // pseudo-angles' rounding). The winding number is the sector test at q itself.
            const float len = std::sqrt(qq), sinA = r / len, cosA = std::sqrt(1 - sinA * sinA);
            const Vec2f d = q * (1.0f / len);
            const Vec2f lo(d.x * cosA + d.y * sinA, -d.x * sinA + d.y * cosA);
            const Vec2f hi(d.x * cosA - d.y * sinA, d.x * sinA + d.y * cosA);
            s0 = sectorOf(lo), s1 = sectorOf(hi);
            const size_t span = s1 >= s0 ? s1 - s0 : s1 + n - s0; // sectors from s0 on to s1
            cull = span + 3 < n; // else nearly every sector: the whole loop
            // Culled, the winding number comes from the sector test at q, not the crossings.
            if (cull) crossings = false;
        }
        if (!cull) {
            for (size_t i = 0; i < n; ++i) sector(i);
        } else {
            // Wrapped by comparison, not %: a 64-bit division per sector showed in the profile.
            const size_t i0 = s0 > 0 ? s0 - 1 : n - 1, i1 = s1 + 1 < n ? s1 + 1 : 0;
            for (size_t i = i0;; i = i + 1 < n ? i + 1 : 0) {
                sector(i);
                if (i == i1) break;
            }
            if (!qInside) {
                const size_t iq = sectorOf(q);
                const Vec2f a = m_v[iq].p(), b = m_v[iq + 1 < n ? iq + 1 : 0].p();
                winding = m_v[iq].edge && cross(b - a, q - a) >= 0 ? 1 : 0;
            }
        }
    } else {
        const std::vector<Vec2f> loop = outline();
        for (size_t i = 0; i < loop.size(); ++i) edge(loop[i], loop[(i + 1) % loop.size()]);
    }
    if (qInside) winding = 1;
    // Every edge's angle sums to 2π × the winding number; the crossing ones were replaced above.
    const double mass = (2 * kPi * double(winding) + sum) / (2 * kPi);
    return std::clamp(mass, 0.0, 1.0);
}

bool GroupBoundary::sameAs(const GroupBoundary& o) const {
    auto bits = [](const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    auto same = [](const auto& a, const auto& b) {
        return a.size() == b.size() &&
               (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
    };
    return m_kind == o.m_kind && bits(m_plane, o.m_plane) && m_pivot == o.m_pivot &&
           same(m_v, o.m_v) && same(m_bins, o.m_bins) && bits(m_angle0, o.m_angle0) &&
           bits(m_cos0, o.m_cos0) && bits(m_sin0, o.m_sin0) && bits(m_window, o.m_window) &&
           bits(m_eps, o.m_eps) && bits(m_a, o.m_a) && bits(m_b, o.m_b) &&
           bits(m_halfWidth, o.m_halfWidth);
}

uint32_t GroupBoundary::concaveGaps() const {
    uint32_t g = 0;
    for (const Vert& v : m_v) g += v.edge ? 0 : 1;
    return g;
}

bool pointInPolygonWinding(std::span<const Vec2f> loop, Vec2f q) {
    int wn = 0;
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
        Vec2f a = loop[i], b = loop[(i + 1) % n];
        double c = double(b.x - a.x) * double(q.y - a.y) - double(q.x - a.x) * double(b.y - a.y);
        if (a.y <= q.y) {
            if (b.y > q.y && c > 0) ++wn;
        } else if (b.y <= q.y && c < 0) {
            --wn;
        }
    }
    return wn != 0;
}

} // namespace gpm
