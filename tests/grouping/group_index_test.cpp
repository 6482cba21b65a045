// The group index contract: the grid (the render path), the double-layer tree over the group
// centres and the linear scan return the same groups, in the same ascending order, at many
// random points of a few built maps: a traced glass-sphere caustic (floor and walls, groups
// nested in one another), and a map of degenerate and small groups (three-photon triangles,
// collinear strips, coincident disks, tilted planes, tiny groups inside large ones).
#include "engine/grouping/group_index.h"
#include "engine/grouping/grouped_map.h"
#include "engine/integrators/gpm/gpm_integrator.h"
#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"
#include "tests/grouping/test_photons.h"
#include "tests/grouping/traced_caustic.h"
#include "tests/photon/pm_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace gpm;

namespace {
struct Query {
    Vec3f p, n;
};

// What one map's queries showed: how many struck a group, and how many more than one.
struct Coverage {
    size_t queries = 0, struck = 0, several = 0;
};

// Every index answers every query as the scan does; each counts every query it is asked.
template <GroupIndex... Indexes>
Coverage expectSameGroups(const GroupFilter& filter, const std::vector<Query>& queries,
                          const Indexes&... indexes) {
    const GroupScan scan;
    Coverage cov;
    std::vector<uint32_t> want, got;
    GroupQueryCounters counted[sizeof...(Indexes)];
    for (size_t q = 0; q < queries.size(); ++q) {
        const Query& x = queries[q];
        scan.struckGroups(filter, x.p, x.n, want, nullptr);
        EXPECT_TRUE(std::is_sorted(want.begin(), want.end()));
        size_t i = 0;
        auto check = [&](const auto& index) {
            index.struckGroups(filter, x.p, x.n, got, &counted[i++]);
            EXPECT_EQ(got, want) << "index " << i - 1 << ", query " << q << " at (" << x.p.x << ", "
                                 << x.p.y << ", " << x.p.z << ")";
        };
        (check(indexes), ...);
        ++cov.queries;
        cov.struck += !want.empty();
        cov.several += want.size() > 1;
    }
    for (const GroupQueryCounters& c : counted) EXPECT_EQ(c.queries, queries.size());
    return cov;
}

// The grid's first struck group is the scan's lowest.
void expectFirstStruckIsLowest(const GroupedPhotonMap& map, const std::vector<Query>& queries) {
    const GroupScan scan;
    std::vector<uint32_t> want;
    size_t found = 0;
    for (size_t q = 0; q < queries.size(); ++q) {
        const Query& x = queries[q];
        scan.struckGroups(map.filter(), x.p, x.n, want, nullptr);
        const uint32_t first = map.grid().firstStruck(map.filter(), x.p, x.n);
        EXPECT_EQ(first, want.empty() ? UINT32_MAX : want.front()) << "query " << q;
        found += first != UINT32_MAX;
    }
    EXPECT_GT(found, 0u);
}

Coverage expectIndexesAgree(const GroupedPhotonMap& map, const std::vector<Query>& queries) {
    if (!map.groups().empty()) expectFirstStruckIsLowest(map, queries);
    return expectSameGroups(map.filter(), queries, map.grid(), map.centreTree());
}

// Points near and inside the groups: at a random photon of a random group, moved within the
// group's plane by up to `spread` of its radius, lifted off the plane by one of a few heights
// (a hit point's rounding, up to past the plane test's tolerance); half with the group's
// normal, the rest with the normal tilted, reversed or on another axis. Plus points anywhere in
// the map's box.
std::vector<Query> queriesNear(const GroupedPhotonMap& map, size_t count, uint64_t seed,
                               float spread = 1.2f) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1);
    const float heights[] = {0, 1e-7f, -1e-7f, 5e-5f, -5e-5f, 2e-4f, -1e-3f, 1e-2f};
    Vec3f lo(INFINITY), hi(-INFINITY);
    for (const PhotonGroup& g : map.groups()) lo = vmin(lo, g.boxMin), hi = vmax(hi, g.boxMax);
    std::vector<Query> out;
    const auto& groups = map.groups();
    for (size_t q = 0; q < count && !groups.empty(); ++q) {
        if (q % 5 == 4) { // anywhere in the box, upright or along an axis
            const Vec3f t(0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng));
            Vec3f n(0, 0, 0);
            n[int(q % 3)] = q % 2 ? 1.0f : -1.0f;
            out.push_back({lo + (hi - lo) * t, n});
            continue;
        }
        const PhotonGroup& g = groups[size_t(rng() % groups.size())];
        const auto& photons = g.tree.photons();
        if (photons.empty()) continue;
        const BoundaryPlane& pl = g.boundary.plane();
        const Vec3f at = photons[size_t(rng() % photons.size())].position;
        const float r = spread * g.radius * std::abs(u(rng)) * std::abs(u(rng));
        Vec3f p = at + (pl.u * u(rng) + pl.v * u(rng)) * r + g.normal * heights[q % 8];
        Vec3f n = g.normal;
        switch (q % 8) {
        case 1:
            n = normalize(g.normal + pl.u * 0.8f);
            break; // tilted, about 39 degrees
        case 3:
            n = normalize(g.normal + pl.v * 2.0f);
            break; // tilted past the side test
        case 5:
            n = -g.normal;
            break; // the other side
        default:
            break;
        }
        out.push_back({p, n});
    }
    return out;
}

// Degenerate and small groups, each its own history: triangles of three photons, collinear
// strips, coincident disks, small groups inside two large ones on the floor, groups on a wall's
// two sides and on a tilted plane, and noise pairs below the valid size.
struct SmallGroups {
    std::vector<Photon> photons;
    std::vector<Vec3f> normals;
    HistorySet histories;
    uint32_t next = 100;
    void add(const Vec3f& p, const Vec3f& n, uint32_t history) {
        photons.push_back(gpm::testing::testPhoton(p, n, 0, uint32_t(photons.size())));
        normals.push_back(n);
        histories.add({0, history, 0});
    }
};

SmallGroups makeSmallGroups(uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    SmallGroups s;
    const Vec3f up(0, 1, 0), left(-1, 0, 0), right(1, 0, 0);
    const Vec3f tilted = normalize(Vec3f(0.3f, 1, -0.5f));
    const Vec3f tu = normalize(cross(tilted, Vec3f(1, 0, 0))), tv = cross(tilted, tu);
    // Two large overlapping disks on the floor, with small groups inside and across them.
    for (int big = 0; big < 2; ++big) {
        const uint32_t h = s.next++;
        for (int i = 0; i < 600; ++i) {
            const float r = 0.8f * std::sqrt(u(rng)), t = 2 * kPi * u(rng);
            s.add({(big ? 0.5f : -0.5f) + r * std::cos(t), 0, r * std::sin(t)}, up, h);
        }
    }
    for (int k = 0; k < 60; ++k) {
        const uint32_t h = s.next++;
        const Vec3f c(2.4f * u(rng) - 1.2f, 0, 1.6f * u(rng) - 0.8f);
        const int kind = k % 5;
        const float size = 0.01f + 0.1f * u(rng);
        if (kind == 0) { // a triangle of three photons
            for (int i = 0; i < 3; ++i)
                s.add(c + Vec3f(size * (u(rng) - 0.5f), 0, size * (u(rng) - 0.5f)), up, h);
        } else if (kind == 1) { // collinear: a strip
            const float a = 2 * kPi * u(rng);
            for (int i = 0; i < 6; ++i)
                s.add(c + Vec3f(std::cos(a), 0, std::sin(a)) * (size * float(i)), up, h);
        } else if (kind == 2) { // coincident: a tiny disk
            for (int i = 0; i < 5; ++i) s.add(c, up, h);
        } else { // a small random group
            for (int i = 0; i < 4 + int(20 * u(rng)); ++i)
                s.add(c + Vec3f(size * (u(rng) - 0.5f), 0, size * (u(rng) - 0.5f)), up, h);
        }
    }
    // Small groups on both sides of the wall x = 1.5 and on a tilted plane through (0, 1, 0).
    for (int k = 0; k < 30; ++k) {
        const uint32_t h = s.next++;
        const float y = 0.2f + 1.5f * u(rng), z = 2 * u(rng) - 1, size = 0.02f + 0.2f * u(rng);
        const int kind = k % 3;
        for (int i = 0; i < 3 + int(12 * u(rng)); ++i) {
            const float a = size * (u(rng) - 0.5f), b = size * (u(rng) - 0.5f);
            if (kind == 2)
                s.add(Vec3f(0, 1, 0) + tu * (2 * z + a) + tv * (y - 1 + b), tilted, h);
            else
                s.add({1.5f, y + a, z + b}, kind ? right : left, h);
        }
    }
    for (int k = 0; k < 20; ++k) { // noise: below the valid size
        const uint32_t h = s.next++;
        const Vec3f c(2 * u(rng) - 1, 0, 2 * u(rng) - 1);
        s.add(c, up, h), s.add(c + Vec3f(0.01f, 0, 0), up, h);
    }
    return s;
}
} // namespace

TEST(GroupIndex, AllIndexesReturnTheSameGroupsOnAGlassSphereCaustic) {
    // The glass-sphere box's caustic, traced with histories and grouped as gpm renders it.
    const SceneDesc desc = test::parseOrDie(
        test::glassSphereScene("integrator: gpm, width: 32, height: 32, spp: 1, max_depth: 8, "
                               "photons: {caustic: 20000, global: 0, nearest: 50}"));
    ASSERT_FALSE(desc.objects.empty());
    Scene scene(desc, SpectralContext{});
    const PhotonPassResult pass = gpm::testing::traceCausticWithHistories(scene, desc);
    GroupedPhotonMap map;
    buildGroupedMap(pass.caustic, scene, desc.render.grouping, RenderControl{}, map,
                    desc.render.photons.nearest);
    ASSERT_GT(map.groups().size(), 50u);
    const Coverage c = expectIndexesAgree(map, queriesNear(map, 20000, 1));
    std::printf("glass sphere: %zu groups, %zu queries, %zu struck, %zu by several groups\n",
                map.groups().size(), c.queries, c.struck, c.several);
    EXPECT_GT(c.struck, c.queries / 4);   // the queries found the groups
    EXPECT_GT(c.several, c.queries / 50); // and points where groups overlap
}

TEST(GroupIndex, AllIndexesReturnTheSameGroupsOnDegenerateAndSmallGroups) {
    const SmallGroups s = makeSmallGroups(7);
    const Clustering clustering = clusterHistories(s.histories, 3);
    for (bool absorb : {true, false}) {
        GroupMapSettings ms;
        ms.absorbNoise = absorb;
        GroupedPhotonMap map;
        map.build(s.photons, s.normals, clustering, 1.0f, ms);
        ASSERT_EQ(map.groups().size(), clustering.validGroupCount());
        EXPECT_GT(map.degenerateGroups(GroupBoundary::Kind::Strip), 0u);
        EXPECT_GT(map.degenerateGroups(GroupBoundary::Kind::Disk), 0u);
        const Coverage c = expectIndexesAgree(map, queriesNear(map, 20000, 2, 2.0f));
        EXPECT_GT(c.struck, c.queries / 4);
        EXPECT_GT(c.several, c.queries / 20); // the small groups inside the large ones
    }
}

TEST(GroupIndex, EmptyMapStrikesNothing) {
    GroupedPhotonMap map;
    HistorySet h;
    map.build({}, {}, clusterHistories(h, 3), 1.0f, GroupMapSettings{});
    const std::vector<Query> queries = {{{0, 0, 0}, {0, 1, 0}}, {{1, 2, 3}, {-1, 0, 0}}};
    const Coverage c = expectIndexesAgree(map, queries);
    EXPECT_EQ(c.struck, 0u);
}
