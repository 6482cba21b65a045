// Mesh checks shared by the gem tests: closed, outward, flat, convex, triangle quality, and a
// Monte Carlo volume from the facet planes (independent of the divergence-theorem volume).
#pragma once

#include "sceneformat/gems/gem.h"
#include "tests/sceneformat/scene_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace gpm::gemtest {

inline Vec3d pos(const MeshData& m, uint32_t i) {
    return Vec3d(m.positions[i]);
}

// Every directed edge used exactly once and its reverse exactly once: closed and consistently
// oriented; no degenerate triangle.
inline ::testing::AssertionResult isClosed(const MeshData& m) {
    if (m.facetIds.size() != m.triangles.size())
        return ::testing::AssertionFailure() << "facetIds and triangles differ in size";
    std::map<std::pair<uint32_t, uint32_t>, int> directed;
    for (auto& t : m.triangles) {
        for (int i = 0; i < 3; ++i) {
            if (t[i] >= m.positions.size()) return ::testing::AssertionFailure() << "bad index";
            ++directed[{t[i], t[(i + 1) % 3]}];
        }
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            return ::testing::AssertionFailure() << "degenerate triangle";
    }
    std::vector<bool> used(m.positions.size(), false);
    for (auto& t : m.triangles)
        for (uint32_t v : t) used[v] = true;
    for (size_t v = 0; v < used.size(); ++v)
        if (!used[v]) return ::testing::AssertionFailure() << "vertex " << v << " unused";
    for (auto& [e, n] : directed) {
        auto rev = directed.find({e.second, e.first});
        if (n != 1 || rev == directed.end() || rev->second != 1)
            return ::testing::AssertionFailure()
                   << "edge " << e.first << "-" << e.second << " used " << n << " times, reverse "
                   << (rev == directed.end() ? 0 : rev->second) << " times";
    }
    return ::testing::AssertionSuccess();
}

struct FacetPlaneFit {
    Vec3d normal{0, 0, 0}, centroid{0, 0, 0};
    double area = 0;
    std::vector<uint32_t> vertices;
};

inline std::vector<FacetPlaneFit> facetPlanes(const MeshData& m) {
    std::vector<FacetPlaneFit> f(m.facetCount);
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        auto& tr = m.triangles[t];
        Vec3d a = pos(m, tr[0]), b = pos(m, tr[1]), c = pos(m, tr[2]);
        Vec3d n = cross(b - a, c - a);
        FacetPlaneFit& p = f[m.facetIds[t]];
        p.normal += n;
        p.centroid += (a + b + c) * (length(n) / 2 / 3);
        p.area += length(n) / 2;
        for (uint32_t v : tr) p.vertices.push_back(v);
    }
    for (auto& p : f) {
        p.centroid /= p.area;
        p.normal = normalize(p.normal);
    }
    return f;
}

using gpm::test::signedVolume;

inline Vec3d meshCentroid(const MeshData& m) {
    Vec3d c{0, 0, 0};
    for (size_t i = 0; i < m.positions.size(); ++i) c += pos(m, uint32_t(i));
    return c / double(m.positions.size());
}

// Positive volume, every facet facing away from the centroid, every triangle of a facet facing
// the same way as the facet.
inline ::testing::AssertionResult isOutward(const MeshData& m) {
    if (signedVolume(m) <= 0) return ::testing::AssertionFailure() << "signed volume <= 0";
    auto planes = facetPlanes(m);
    Vec3d c = meshCentroid(m);
    for (uint32_t f = 0; f < planes.size(); ++f)
        if (dot(planes[f].normal, planes[f].centroid - c) <= 0)
            return ::testing::AssertionFailure()
                   << "facet " << f << " (" << m.facetKinds[f] << ") faces the centroid";
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        auto& tr = m.triangles[t];
        Vec3d n = normalize(cross(pos(m, tr[1]) - pos(m, tr[0]), pos(m, tr[2]) - pos(m, tr[0])));
        if (dot(n, planes[m.facetIds[t]].normal) < 1 - 1e-6)
            return ::testing::AssertionFailure() << "triangle " << t << " turned in its facet";
    }
    return ::testing::AssertionSuccess();
}

// All vertices of each facet within `tol` of the facet's plane.
inline ::testing::AssertionResult isFlat(const MeshData& m, double tol) {
    auto planes = facetPlanes(m);
    for (uint32_t f = 0; f < planes.size(); ++f)
        for (uint32_t v : planes[f].vertices) {
            double d = std::abs(dot(planes[f].normal, pos(m, v) - planes[f].centroid));
            if (d > tol)
                return ::testing::AssertionFailure() << "facet " << f << " (" << m.facetKinds[f]
                                                     << ") vertex off its plane by " << d;
        }
    return ::testing::AssertionSuccess();
}

// Every vertex behind every facet plane (the solid is convex).
inline ::testing::AssertionResult isConvex(const MeshData& m, double tol) {
    auto planes = facetPlanes(m);
    for (uint32_t f = 0; f < planes.size(); ++f)
        for (size_t v = 0; v < m.positions.size(); ++v)
            if (dot(planes[f].normal, pos(m, uint32_t(v)) - planes[f].centroid) > tol)
                return ::testing::AssertionFailure() << "vertex " << v << " in front of facet " << f
                                                     << " (" << m.facetKinds[f] << ")";
    return ::testing::AssertionSuccess();
}

inline double minAngleDegrees(const MeshData& m) {
    double worst = 180;
    for (auto& t : m.triangles)
        for (int i = 0; i < 3; ++i) {
            Vec3d a = pos(m, t[i]), u = pos(m, t[(i + 1) % 3]) - a, v = pos(m, t[(i + 2) % 3]) - a;
            worst = std::min(worst, std::atan2(length(cross(u, v)), dot(u, v)) * 180 / M_PI);
        }
    return worst;
}

inline double angleDeg(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    double worst = 180;
    const Vec3d p[3] = {a, b, c};
    for (int i = 0; i < 3; ++i) {
        Vec3d u = p[(i + 1) % 3] - p[i], v = p[(i + 2) % 3] - p[i];
        worst = std::min(worst, std::atan2(length(cross(u, v)), dot(u, v)) * 180 / M_PI);
    }
    return worst;
}

// An upper bound on the smallest angle of any triangulation of each facet polygon (no extra
// points): the triangle on a boundary edge ab has some third corner v, so it is no better than
// the best v. A facet with a tiny edge (a small culet's edge on a main) forces a thin triangle.
inline std::vector<double> facetAngleBounds(const MeshData& m) {
    std::vector<std::map<std::pair<uint32_t, uint32_t>, int>> edges(m.facetCount);
    for (size_t t = 0; t < m.triangles.size(); ++t)
        for (int i = 0; i < 3; ++i)
            ++edges[m.facetIds[t]][{m.triangles[t][i], m.triangles[t][(i + 1) % 3]}];
    std::vector<double> bound(m.facetCount, 180);
    for (uint32_t f = 0; f < m.facetCount; ++f) {
        std::vector<std::pair<uint32_t, uint32_t>> boundary;
        std::vector<uint32_t> corners;
        for (auto& [e, n] : edges[f])
            if (!edges[f].count({e.second, e.first})) {
                boundary.push_back(e);
                corners.push_back(e.first);
            }
        for (auto& [a, b] : boundary) {
            double best = 0;
            for (uint32_t v : corners)
                if (v != a && v != b)
                    best = std::max(best, angleDeg(pos(m, a), pos(m, b), pos(m, v)));
            bound[f] = std::min(bound[f], best);
        }
    }
    return bound;
}

// Every triangle at least min(1°, what its facet's shape allows).
inline ::testing::AssertionResult noAvoidableSlivers(const MeshData& m) {
    auto bound = facetAngleBounds(m);
    for (size_t t = 0; t < m.triangles.size(); ++t) {
        auto& tr = m.triangles[t];
        double q = angleDeg(pos(m, tr[0]), pos(m, tr[1]), pos(m, tr[2]));
        double need = std::min(1.0, bound[m.facetIds[t]]) * (1 - 1e-3); // float corners
        if (q < need)
            return ::testing::AssertionFailure()
                   << "triangle " << t << " of " << m.facetKinds[m.facetIds[t]] << ": " << q
                   << "° where the facet allows " << bound[m.facetIds[t]] << "°";
    }
    return ::testing::AssertionSuccess();
}

inline std::map<std::string, int> countKinds(const MeshData& m) {
    std::map<std::string, int> k;
    for (auto& s : m.facetKinds) ++k[s];
    return k;
}

struct Box {
    Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
};
inline Box bounds(const MeshData& m) {
    Box b;
    for (auto& p : m.positions) {
        b.lo = vmin(b.lo, Vec3d(p));
        b.hi = vmax(b.hi, Vec3d(p));
    }
    return b;
}

// Bounds of the vertices of the facets of one kind.
inline Box kindBounds(const MeshData& m, const std::string& kind) {
    Box b;
    for (size_t t = 0; t < m.triangles.size(); ++t)
        if (m.facetKinds[m.facetIds[t]] == kind)
            for (uint32_t v : m.triangles[t]) {
                b.lo = vmin(b.lo, pos(m, v));
                b.hi = vmax(b.hi, pos(m, v));
            }
    return b;
}

// Volume by sampling the bounding box (fixed seed) against the facet half-spaces; returns the
// estimate and its standard error.
inline std::pair<double, double> monteCarloVolume(const MeshData& m, int samples, uint64_t seed) {
    auto planes = facetPlanes(m);
    Box b = bounds(m);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0, 1);
    int hits = 0;
    for (int i = 0; i < samples; ++i) {
        Vec3d p{b.lo.x + (b.hi.x - b.lo.x) * u(rng), b.lo.y + (b.hi.y - b.lo.y) * u(rng),
                b.lo.z + (b.hi.z - b.lo.z) * u(rng)};
        bool in = true;
        for (auto& f : planes)
            if (dot(f.normal, p - f.centroid) > 0) {
                in = false;
                break;
            }
        hits += in;
    }
    double boxV = (b.hi.x - b.lo.x) * (b.hi.y - b.lo.y) * (b.hi.z - b.lo.z);
    double p = double(hits) / samples;
    return {p * boxV, std::sqrt(p * (1 - p) / samples) * boxV};
}

// The structural checks every generated stone must pass.
inline void expectSound(const GemDesc& g, const MeshData& m, const std::string& what) {
    SCOPED_TRACE(what);
    EXPECT_TRUE(isClosed(m));
    EXPECT_TRUE(isOutward(m));
    EXPECT_TRUE(isFlat(m, 1e-6 * g.diameter));
    EXPECT_TRUE(isConvex(m, 1e-6 * g.diameter));
    // Pointed culets and step cuts (the princess is always pointed): no triangle under 1°. A
    // culet puts a tiny edge on each main, so there only the facet-relative bound holds.
    if (g.proportions.culet == 0 || g.cut == GemCut::Emerald || g.cut == GemCut::Princess) {
        EXPECT_GT(minAngleDegrees(m), 1.0);
    }
    EXPECT_TRUE(noAvoidableSlivers(m));
    EXPECT_EQ(m.facetKinds.size(), m.facetCount);
    for (auto& p : m.positions) EXPECT_TRUE(isFinite(p));
}

inline std::string describe(const GemDesc& g) {
    std::ostringstream s;
    s << toString(g.cut) << " ratio " << g.ratio << " table " << g.proportions.table << " crown "
      << g.proportions.crownAngle << " pavilion " << g.proportions.pavilionAngle << " girdle "
      << g.proportions.girdle << " culet " << g.proportions.culet;
    return s.str();
}

inline constexpr double kDeg = M_PI / 180;

// Crown height (1 - t)/2·tan c, pavilion depth tan p / 2 and total depth (/ width): bezels at the
// crown angle and mains at the pavilion angle where the outline is widest.
inline void expectBrilliantDepths(const GemDesc& g, const MeshData& m) {
    GemMetrics mt = measureGem(g, m);
    const GemProportions& p = g.proportions;
    double crownH = (1 - p.table) / 2 * std::tan(p.crownAngle * kDeg);
    double pavD = std::tan(p.pavilionAngle * kDeg) / 2;
    EXPECT_NEAR(mt.crownHeight, crownH, 1e-5) << describe(g);
    EXPECT_NEAR(mt.pavilionDepth, pavD, 1e-5) << describe(g);
    EXPECT_NEAR(mt.totalDepth, crownH + p.girdle + pavD, 1e-5) << describe(g);
}

} // namespace gpm::gemtest
