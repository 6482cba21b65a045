// The grouped map's N-nearest search across struck groups against brute force, the surface-side
// filter at a zero-thickness wall, the noise fallback, and the regions pixel reuse compares. (The
// group indexes against each other: group_index_test.cpp.)
#include "engine/grouping/grouped_map.h"
#include "tests/grouping/test_photons.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>

using namespace gpm;

namespace {
struct BeamScene {
    std::vector<Photon> photons;
    std::vector<Vec3f> normals;
    HistorySet histories;
};

using gpm::testing::testPhoton;

// Beams (disks of photons) on a floor (y = 0, lit from above) and on both sides of a
// zero-thickness wall x = 0 (left side lit from -x, right side from +x), plus noise pairs.
BeamScene makeScene(uint64_t seed, int beams) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    BeamScene s;
    uint32_t beam = 0;
    auto addBeam = [&](int surface, float a, float b, float rad, int count) {
        for (int i = 0; i < count; ++i) {
            float r = rad * std::sqrt(u(rng)), t = 2 * kPi * u(rng);
            float x = a + r * std::cos(t), y = b + r * std::sin(t);
            Vec3f p, n;
            uint32_t facet;
            if (surface == 0)
                p = {x, 0, y}, n = {0, 1, 0}, facet = 0;
            else if (surface == 1)
                p = {0, x, y}, n = {-1, 0, 0}, facet = 1;
            else
                p = {0, x, y}, n = {1, 0, 0}, facet = 1;
            s.photons.push_back(testPhoton(p, n, facet, uint32_t(s.photons.size())));
            s.normals.push_back(n);
            s.histories.add({0, 100 + beam, facet * 2 + (surface == 2)});
        }
        ++beam;
    };
    for (int k = 0; k < beams; ++k) {
        int surface = k % 3;
        float a = surface == 0 ? 4 * u(rng) - 2 : 2 * u(rng), b = 4 * u(rng) - 2;
        addBeam(surface, a, b, 0.05f + 0.3f * u(rng), 3 + int(60 * u(rng)));
    }
    for (int k = 0; k < 20; ++k) addBeam(k % 3, u(rng), u(rng), 0.1f, 2); // noise groups
    return s;
}

struct Built {
    BeamScene scene;
    Clustering clustering;
    GroupedPhotonMap map;
};

// A random query on one of makeScene's surfaces (0: the floor, 1 and 2: the wall's two sides)
// over the beams' extent: the point and the oriented normal.
void randomQuery(std::mt19937_64& rng, int surface, Vec3f& p, Vec3f& n) {
    std::uniform_real_distribution<float> u(-2.2f, 2.2f);
    if (surface == 0)
        p = {u(rng), 0, u(rng)}, n = {0, 1, 0};
    else
        p = {0, std::abs(u(rng)), u(rng)}, n = {surface == 1 ? -1.0f : 1.0f, 0, 0};
}

std::unique_ptr<Built> buildMap(uint64_t seed, int beams) {
    auto b = std::make_unique<Built>();
    b->scene = makeScene(seed, beams);
    b->clustering = clusterHistories(b->scene.histories, 3);
    b->map.build(b->scene.photons, b->scene.normals, b->clustering, 1.0f, GroupMapSettings{});
    return b;
}
} // namespace

TEST(GroupedMap, SharedSearchMatchesBruteForce) {
    auto b = buildMap(1, 300);
    const GroupedPhotonMap& map = b->map;
    EXPECT_EQ(map.groups().size(), b->clustering.validGroupCount());
    std::mt19937_64 rng(9);
    std::vector<uint32_t> tree;
    std::vector<GatheredPhoton> got;
    size_t nonEmpty = 0;
    auto ctxOwner = std::make_unique<GroupQueryContext>(map);
    GroupQueryContext& ctx = *ctxOwner;
    for (int q = 0; q < 3000; ++q) {
        Vec3f p, n;
        randomQuery(rng, q % 3, p, n);
        map.struckGroups(p, n, tree, &ctx.counters); // the grid
        nonEmpty += !tree.empty();
        // N nearest across the struck groups == brute force over their photons.
        map.gatherFrom(ctx, tree, p, 10, INFINITY, got);
        std::vector<float> ref;
        for (uint32_t g : tree)
            for (auto& ph : map.groups()[g].tree.photons())
                ref.push_back(lengthSquared(ph.position - p));
        std::sort(ref.begin(), ref.end());
        ref.resize(std::min<size_t>(ref.size(), 10));
        std::vector<float> mine;
        for (auto& g : got) mine.push_back(g.d2);
        std::sort(mine.begin(), mine.end());
        ASSERT_EQ(mine, ref);
        // gather() is exactly struck groups + merge.
        std::vector<GatheredPhoton> viaLookup;
        map.gather(ctx, p, n, 10, INFINITY, viaLookup);
        ASSERT_EQ(viaLookup.size(), got.size());
        // The shared filtered tree == each struck group's own tree in turn.
        std::vector<GatheredPhoton> perGroup;
        map.gatherFromGroupTrees(ctx, tree, p, 10, INFINITY, perGroup);
        std::vector<float> theirs;
        for (auto& g : perGroup) theirs.push_back(g.d2);
        std::sort(theirs.begin(), theirs.end());
        ASSERT_EQ(theirs, ref);
    }
    EXPECT_GT(nonEmpty, 300u); // the test exercised real hits
    // The context's counts reach the map when it ends.
    EXPECT_EQ(map.counters().queries, 0u);
    const uint64_t counted = ctx.counters.queries;
    ctxOwner.reset();
    const GroupQueryCounters c = map.counters();
    EXPECT_EQ(c.queries, counted);
    EXPECT_GT(c.queries, 0u);
    EXPECT_LT(double(c.nodesVisited) / double(c.queries),
              double(map.groups().size())); // the first layer prunes
    EXPECT_GT(map.gridCells(), 0u);
    EXPECT_GE(map.gridEntries(), map.groups().size());
}

TEST(GroupedMap, ZeroThicknessWallDoesNotLeak) {
    // One beam on the left side of the wall x = 0 (lit from -x).
    BeamScene s;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    for (int i = 0; i < 200; ++i) {
        Vec3f p(0, 1 + u(rng), u(rng));
        s.photons.push_back(testPhoton(p, {-1, 0, 0}, 1, uint32_t(i)));
        s.normals.push_back({-1, 0, 0});
        s.histories.add({0, 50, 2});
    }
    // Two noise photons at the beam's centre: one lit from the same side (absorbed by the beam),
    // one from the dark side (must stay dropped: absorbing it would leak).
    s.photons.push_back(testPhoton({0, 1, 0.01f}, {-1, 0, 0}, 1, 200));
    s.normals.push_back({-1, 0, 0});
    s.histories.add({0, 51, 2});
    s.photons.push_back(testPhoton({0, 1, 0.02f}, {1, 0, 0}, 1, 201));
    s.normals.push_back({1, 0, 0});
    s.histories.add({0, 52, 3});
    Clustering c = clusterHistories(s.histories, 3);
    GroupedPhotonMap map;
    map.build(s.photons, s.normals, c, 1.0f, GroupMapSettings{});
    ASSERT_EQ(map.groups().size(), 1u);
    EXPECT_EQ(map.absorbedNoise(), std::vector<uint32_t>{200});
    std::vector<GatheredPhoton> out;
    GroupQueryContext ctx(map);
    EXPECT_EQ(map.gather(ctx, {0, 1, 0}, {-1, 0, 0}, 50, INFINITY, out), 50u);   // the lit side
    EXPECT_EQ(map.gather(ctx, {0, 1, 0}, {1, 0, 0}, 50, INFINITY, out), 0u);     // the other side
    EXPECT_EQ(map.gather(ctx, {0.01f, 1, 0}, {0, 1, 0}, 50, INFINITY, out), 0u); // a floor nearby
    EXPECT_EQ(map.gather(ctx, {0, 1.7f, 0}, {-1, 0, 0}, 50, INFINITY, out), 0u); // off the beam
    // Standard PM's single kd-tree returns them on the wrong side too.
    std::vector<Photon> lit(s.photons.begin(), s.photons.begin() + 200);
    PhotonKdTree all(lit);
    KdTreeLookup pm(&all, 1.0f);
    QueryContext pmCtx(pm);
    EXPECT_EQ(pm.gather(pmCtx, {0, 1, 0}, {1, 0, 0}, 50, INFINITY, out), 50u);
}

TEST(GroupedMap, NoiseGroupsAreDroppedAndCounted) {
    auto b = buildMap(2, 60);
    uint64_t valid = b->clustering.validPhotonCount();
    // Without the fallback exactly the valid photons are kept.
    GroupMapSettings off;
    off.absorbNoise = false;
    GroupedPhotonMap strict;
    strict.build(b->scene.photons, b->scene.normals, b->clustering, 1.0f, off);
    EXPECT_EQ(strict.photonCount(), valid);
    EXPECT_TRUE(strict.absorbedNoise().empty());
    // With it, the absorbed photons are noise photons inside a same-side valid boundary.
    const GroupedPhotonMap& map = b->map;
    EXPECT_EQ(map.photonCount(), valid + map.absorbedNoise().size());
    EXPECT_LT(map.photonCount(), b->scene.photons.size());
    for (uint32_t i : map.absorbedNoise()) {
        EXPECT_FALSE(b->clustering.isValid(b->clustering.groupOf[i]));
        std::vector<uint32_t> struck;
        strict.struckGroups(b->scene.photons[i].position, b->scene.normals[i], struck);
        EXPECT_FALSE(struck.empty());
    }
    EXPECT_EQ(map.counters().queries, 0u); // build-time queries are not counted
    EXPECT_GT(map.memoryBytes(), valid * sizeof(Photon));
    EXPECT_EQ(map.treeNodes(), map.groups().size());
    for (auto& g : map.groups()) {
        EXPECT_TRUE(std::isfinite(g.radius));
        for (auto& ph : g.tree.photons()) {
            EXPECT_LE(length(ph.position - g.center), g.radius * 1.0001f);
            EXPECT_TRUE(g.boundary.contains(ph.position));
        }
    }
}

TEST(GroupedMap, EmptyMap) {
    GroupedPhotonMap map;
    HistorySet h;
    Clustering c = clusterHistories(h, 3);
    map.build({}, {}, c, 1.0f, GroupMapSettings{});
    std::vector<GatheredPhoton> out;
    EXPECT_TRUE(map.empty());
    GroupQueryContext ctx(map);
    EXPECT_EQ(map.gather(ctx, {0, 0, 0}, {0, 1, 0}, 10, INFINITY, out), 0u);
}

TEST(GroupedMap, RegionsSplitAtBoundaries) {
    // Two overlapping beams on the floor (A around x = -0.3, B around x = +0.3, radius 0.5) with
    // different histories, so two groups whose boundaries overlap on -0.2 < x < 0.2.
    BeamScene s;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    for (int beam = 0; beam < 2; ++beam)
        for (int i = 0; i < 400; ++i) {
            float r = 0.5f * std::sqrt(u(rng)), t = 2 * kPi * u(rng);
            Vec3f p((beam ? 0.3f : -0.3f) + r * std::cos(t), 0, r * std::sin(t));
            s.photons.push_back(testPhoton(p, {0, 1, 0}, 0, uint32_t(s.photons.size())));
            s.normals.push_back({0, 1, 0});
            s.histories.add({0, 60u + uint32_t(beam), 0});
        }
    Clustering c = clusterHistories(s.histories, 3);
    GroupedPhotonMap map;
    map.build(s.photons, s.normals, c, 1.0f, GroupMapSettings{});
    ASSERT_EQ(map.groups().size(), 2u);
    const Vec3f up(0, 1, 0);
    auto struck = [&](const Vec3f& p, const Vec3f& n) {
        std::vector<uint32_t> g;
        map.struckGroups(p, n, g);
        return g;
    };
    const Vec3f onlyA1(-0.55f, 0, 0), onlyA2(-0.5f, 0, 0.1f), both1(0, 0, 0),
        both2(0.05f, 0, -0.1f);
    const Vec3f onlyB(0.55f, 0, 0), outside(2, 0, 2);
    ASSERT_EQ(struck(onlyA1, up).size(), 1u);
    ASSERT_EQ(struck(onlyA2, up), struck(onlyA1, up));
    ASSERT_EQ(struck(both1, up).size(), 2u);
    ASSERT_EQ(struck(both2, up).size(), 2u);
    ASSERT_EQ(struck(onlyB, up).size(), 1u);
    ASSERT_NE(struck(onlyB, up), struck(onlyA1, up));
    ASSERT_TRUE(struck(outside, up).empty());

    auto region = [&](const PhotonLookup& l, const Vec3f& p, const Vec3f& n) {
        std::vector<PhotonLookup::RegionEntry> r;
        std::unique_ptr<QueryContext> ctx = l.makeContext();
        EXPECT_EQ(l.region(*ctx, p, n, r), &l == &map);
        return r;
    };
    auto sim = [&](const Vec3f& p, const Vec3f& q) {
        return regionSimilarity(region(map, p, up), region(map, q, up));
    };
    const auto a = region(map, onlyA1, up), ab = region(map, both1, up);
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(ab.size(), 2u);
    EXPECT_GT(a[0].weight, 0.0f);
    EXPECT_EQ(sim(onlyA1, onlyA2), 1.0f); // same group, another point
    EXPECT_EQ(sim(both1, both2), 1.0f);
    // A only vs A and B: two beams of equal density, so A holds about half the weight: never
    // shared (the reuse threshold is 0.95).
    EXPECT_NEAR(sim(onlyA1, both1), 0.5f, 0.15f);
    EXPECT_EQ(sim(onlyB, onlyA1), 0.0f);
    EXPECT_EQ(sim(outside, onlyA1), 0.0f);
    EXPECT_EQ(sim(outside, outside), 1.0f);
    EXPECT_TRUE(region(map, onlyA1, -up).empty()); // the unlit side of the floor strikes nothing
    // The region does not depend on what the context queried before (its cached last query).
    std::vector<GatheredPhoton> out;
    GroupQueryContext ctx(map);
    std::vector<PhotonLookup::RegionEntry> r;
    map.gather(ctx, both1, up, 10, INFINITY, out);
    ASSERT_TRUE(map.region(ctx, onlyA1, up, r));
    EXPECT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].id, a[0].id);
    map.gather(ctx, onlyA1, up, 10, INFINITY, out);
    ASSERT_TRUE(map.region(ctx, both1, up, r));
    EXPECT_EQ(r.size(), 2u);
    // A plain kd-tree lookup has no regions (one region everywhere).
    PhotonKdTree all(s.photons);
    KdTreeLookup plain(&all, 1.0f);
    EXPECT_TRUE(region(plain, onlyA1, up).empty());

    // Many groups: for random point pairs (half of them close together, so many share their
    // groups), keys are equal exactly when the struck lists are, and 0 exactly when empty.
    auto b = buildMap(5, 300);
    const GroupedPhotonMap& big = b->map;
    GroupQueryContext bigCtx(big);
    std::uniform_real_distribution<float> near(-0.05f, 0.05f);
    size_t equalNonEmpty = 0, differ = 0, collisions = 0, splits = 0;
    for (int q = 0; q < 2000; ++q) {
        const int surface = q % 3;
        Vec3f p, n, p2, n2;
        randomQuery(rng, surface, p, n);
        randomQuery(rng, surface, p2, n2);
        if (q % 2 == 0) // a neighbour on the same surface instead
            p2 = p +
                 (surface == 0 ? Vec3f(near(rng), 0, near(rng)) : Vec3f(0, near(rng), near(rng)));
        std::vector<uint32_t> g1, g2;
        big.struckGroups(p, n, g1);
        big.struckGroups(p2, n, g2);
        std::vector<PhotonLookup::RegionEntry> r1, r2;
        ASSERT_TRUE(big.region(bigCtx, p, n, r1));
        ASSERT_TRUE(big.region(bigCtx, p2, n, r2));
        ASSERT_EQ(r1.size(), g1.size()) << "query " << q;
        for (size_t i = 0; i < r1.size(); ++i) ASSERT_EQ(r1[i].id, g1[i]) << "query " << q;
        const float similarity = regionSimilarity(r1, r2);
        if (g1 == g2) {
            ASSERT_EQ(similarity, 1.0f) << "query " << q;
            equalNonEmpty += !g1.empty();
        } else {
            ++differ;
            collisions += similarity == 1.0f; // different lists read as the same region
            splits += !g1.empty() && !g2.empty();
        }
    }
    std::printf("regions over 2000 pairs: %zu equal non-empty lists, %zu different (%zu both "
                "non-empty), %zu read as equal\n",
                equalNonEmpty, differ, splits, collisions);
    EXPECT_EQ(collisions, 0u);
    EXPECT_GT(equalNonEmpty, 100u); // the test saw shared regions
    EXPECT_GT(splits, 100u);        // and boundaries between two non-empty regions
}
