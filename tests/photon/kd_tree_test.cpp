// The photon kd-tree against a brute-force scan, on random, clustered and degenerate point sets;
// and the packed photon fields (half power, octahedral direction).
#include "engine/photon_map/kd_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <set>

using namespace gpm;

namespace {

std::vector<Photon> makePhotons(const std::vector<Vec3f>& pts) {
    std::vector<Photon> ph(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        ph[i] = Photon{};
        ph[i].position = pts[i];
        ph[i].index = uint32_t(i);
    }
    return ph;
}

float d2(const Vec3f& a, const Vec3f& b) {
    float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
    return dx * dx + dy * dy + dz * dz;
}

// Sorted distances of the k nearest within maxD2, by a linear scan.
std::vector<float> bruteKnn(const std::vector<Vec3f>& pts, const Vec3f& q, uint32_t k,
                            float maxD2) {
    std::vector<float> all;
    for (auto& p : pts)
        if (d2(p, q) <= maxD2) all.push_back(d2(p, q));
    std::sort(all.begin(), all.end());
    if (all.size() > k) all.resize(k);
    return all;
}

std::set<uint32_t> bruteRadius(const std::vector<Vec3f>& pts, const Vec3f& q, float r2) {
    std::set<uint32_t> s;
    for (size_t i = 0; i < pts.size(); ++i)
        if (d2(pts[i], q) <= r2) s.insert(uint32_t(i));
    return s;
}

// Checks k-NN and radius queries on `pts` against brute force for `queries` random query points.
void checkAgainstBrute(const std::vector<Vec3f>& pts, const std::vector<Vec3f>& queries,
                       const std::vector<uint32_t>& ks, float radius, uint32_t leafSize) {
    PhotonKdTree tree(makePhotons(pts), leafSize);
    ASSERT_EQ(tree.size(), pts.size());
    std::vector<PhotonNeighbor> out;
    const float inf = std::numeric_limits<float>::infinity();
    for (const Vec3f& q : queries) {
        for (uint32_t k : ks) {
            for (float cap : {inf, radius * radius}) {
                tree.nearest(q, k, cap, out);
                std::vector<float> got;
                for (auto& n : out) {
                    got.push_back(n.d2);
                    // The slot's photon really is at that distance.
                    ASSERT_EQ(n.d2, d2(tree[n.slot].position, q));
                }
                std::sort(got.begin(), got.end());
                std::vector<float> want = bruteKnn(pts, q, k, cap);
                ASSERT_EQ(got, want) << "k=" << k << " cap=" << cap;
                // The heap front is the farthest.
                if (!out.empty()) {
                    ASSERT_EQ(out.front().d2, got.back());
                }
                // No photon is returned twice.
                std::set<uint32_t> slots;
                for (auto& n : out) slots.insert(n.slot);
                ASSERT_EQ(slots.size(), out.size());
            }
        }
        tree.withinRadius(q, radius * radius, out);
        std::set<uint32_t> got;
        for (auto& n : out) got.insert(tree[n.slot].index);
        ASSERT_EQ(got.size(), out.size());
        ASSERT_EQ(got, bruteRadius(pts, q, radius * radius));
    }
}

std::vector<Vec3f> randomQueries(std::mt19937& rng, int n, float lo, float hi) {
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<Vec3f> q;
    for (int i = 0; i < n; ++i) q.emplace_back(u(rng), u(rng), u(rng));
    return q;
}

} // namespace

TEST(KdTree, RandomUniformMatchesBruteForce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 5000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
    for (uint32_t leaf : {1u, 6u, 32u})
        checkAgainstBrute(pts, randomQueries(rng, 60, -1.2f, 1.2f), {1, 7, 50, 400}, 0.2f, leaf);
}

TEST(KdTree, ClusteredMatchesBruteForce) {
    std::mt19937 rng(11);
    std::normal_distribution<float> g(0, 1);
    std::uniform_real_distribution<float> u(-10, 10);
    std::vector<Vec3f> pts;
    for (int c = 0; c < 8; ++c) {
        Vec3f centre(u(rng), u(rng), u(rng));
        float s = c % 2 ? 0.01f : 0.3f;
        for (int i = 0; i < 600; ++i) pts.push_back(centre + Vec3f(g(rng), g(rng), g(rng)) * s);
    }
    auto queries = randomQueries(rng, 30, -10, 10);
    for (int i = 0; i < 30; ++i) queries.push_back(pts[size_t(i) * 157 % pts.size()]);
    checkAgainstBrute(pts, queries, {1, 50, 1000}, 0.5f, 6);
}

TEST(KdTree, AllCoincident) {
    std::vector<Vec3f> pts(777, Vec3f(0.25f, -1.0f, 3.0f));
    std::mt19937 rng(3);
    auto queries = randomQueries(rng, 10, -2, 2);
    queries.push_back(pts[0]);
    checkAgainstBrute(pts, queries, {1, 50, 777, 2000}, 3.0f, 6);
}

TEST(KdTree, AllOnALine) {
    std::vector<Vec3f> pts;
    for (int i = 0; i < 3000; ++i) pts.emplace_back(0.5f, float(i % 1000) * 0.001f, -2.0f);
    std::mt19937 rng(5);
    auto queries = randomQueries(rng, 20, -1, 1);
    queries.emplace_back(0.5f, 0.5f, -2.0f);
    checkAgainstBrute(pts, queries, {1, 50, 600}, 0.05f, 6);
}

TEST(KdTree, AllOnAPlane) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 4000; ++i) pts.emplace_back(u(rng), 0.0f, u(rng));
    auto queries = randomQueries(rng, 30, -1, 1);
    for (auto& q : queries) q.y *= 0.1f;
    checkAgainstBrute(pts, queries, {1, 50, 300}, 0.1f, 6);
}

TEST(KdTree, KLargerThanMapReturnsAll) {
    std::vector<Vec3f> pts{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}};
    PhotonKdTree tree(makePhotons(pts));
    std::vector<PhotonNeighbor> out;
    EXPECT_EQ(tree.nearest({0, 0, 0}, 10000, std::numeric_limits<float>::infinity(), out), 3u);
    EXPECT_EQ(out.front().d2, 4.0f);
    EXPECT_EQ(tree.nearest({0, 0, 0}, 10000, 1.0f, out), 2u); // the cap is inclusive
}

TEST(KdTree, EmptyMap) {
    PhotonKdTree tree;
    std::vector<PhotonNeighbor> out{{1, 2}};
    EXPECT_EQ(tree.nearest({0, 0, 0}, 50, 1.0f, out), 0u);
    EXPECT_TRUE(out.empty());
    EXPECT_EQ(tree.withinRadius({0, 0, 0}, 1.0f, out), 0u);
    PhotonKdTree built(std::vector<Photon>{});
    EXPECT_EQ(built.nearest({0, 0, 0}, 50, 1.0f, out), 0u);
    EXPECT_EQ(built.bytes(), 0u);
}

TEST(KdTree, BuildIsDeterministicAndKeepsEveryPhoton) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 100000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
    PhotonKdTree a(makePhotons(pts)), b(makePhotons(pts));
    ASSERT_EQ(a.size(), b.size());
    std::vector<char> seen(pts.size(), 0);
    for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a[uint32_t(i)].index, b[uint32_t(i)].index);
        seen[a[uint32_t(i)].index] = 1;
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), long(pts.size()));
    EXPECT_EQ(a.bytes(), pts.size() * 32);
}

TEST(KdTree, KeyedSearchOverSortedLeavesMatchesBruteForceOnTheKeptPhotons) {
    // GPM's shared tree: every photon has a key (its group), leaves are sorted by key, and the
    // search keeps only some keys. It must find the k nearest of the kept photons, as a scan
    // does, for leaf sizes that split runs of a key across leaves and inner nodes alike.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<Vec3f> pts;
    std::vector<uint32_t> keyOf;
    for (int i = 0; i < 20000; ++i) {
        pts.emplace_back(u(rng), u(rng), 0.1f * u(rng));
        keyOf.push_back(uint32_t(rng() % 40)); // 40 overlapping "groups"
    }
    for (uint32_t leaf : {1u, 4u, 16u}) {
        PhotonKdTree tree(makePhotons(pts), leaf);
        tree.sortLeaves(
            [&](const Photon& a, const Photon& b) { return keyOf[a.index] < keyOf[b.index]; });
        std::vector<uint32_t> keys(tree.size());
        for (size_t s = 0; s < tree.size(); ++s) keys[s] = keyOf[tree[uint32_t(s)].index];
        std::vector<PhotonNeighbor> out;
        for (int q = 0; q < 200; ++q) {
            const Vec3f x(u(rng), u(rng), 0.1f * u(rng));
            std::vector<char> kept(40);
            for (char& c : kept) c = char(rng() % 3 == 0); // about a third of the keys
            std::vector<Vec3f> sub;
            for (size_t i = 0; i < pts.size(); ++i)
                if (kept[keyOf[i]]) sub.push_back(pts[i]);
            const uint32_t k = 1 + uint32_t(rng() % 60);
            const float cap = q % 4 == 0 ? 0.002f : std::numeric_limits<float>::infinity();
            tree.nearestByKey(x, k, cap, out, keys.data(), [&](uint32_t key) { return kept[key]; });
            std::vector<float> got;
            for (const PhotonNeighbor& nb : out) {
                ASSERT_TRUE(kept[keys[nb.slot]]);
                ASSERT_FLOAT_EQ(nb.d2, d2(tree[nb.slot].position, x));
                got.push_back(nb.d2);
            }
            ASSERT_TRUE(std::is_heap(out.begin(), out.end()));
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, bruteKnn(sub, x, k, cap)) << "leaf " << leaf << " query " << q;
        }
    }
}

TEST(KdTree, VectorLeafOffersEqualTheScalarLoop) {
    // offerRun computes four distances at a time and offers only those within the bound: the
    // heap must end as the scalar loop's does, element by element and bit for bit, for every run
    // length (the vector blocks and the scalar tail), with ties and a bound shrinking mid-run.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 4000; ++i) {
        // Every fifth point repeats an earlier one: equal distances, broken by offer order.
        if (i >= 5 && i % 5 == 0)
            pts.push_back(pts[size_t(rng() % size_t(i))]);
        else
            pts.emplace_back(u(rng), u(rng), u(rng));
    }
    const std::vector<Photon> ph = makePhotons(pts);
    std::vector<PhotonNeighbor> a, b;
    for (int q = 0; q < 3000; ++q) {
        const Vec3f x(u(rng), u(rng), u(rng));
        const uint32_t k = 1 + uint32_t(rng() % 40);
        // Several runs into the same heap, as a search's leaves are.
        uint32_t runs[6][2];
        for (auto& r : runs) {
            r[0] = uint32_t(rng() % (pts.size() - 40));
            r[1] = r[0] + uint32_t(rng() % 37);
        }
        // The cap: none, a fixed one, or exactly a photon's distance (offered at the cap).
        float cap = std::numeric_limits<float>::infinity();
        if (q % 3 == 1) cap = 0.3f;
        if (q % 3 == 2) cap = distance2(x, ph[runs[0][0] + 1].position);
        KnnHeap va{a, k, cap}, sc{b, k, cap};
        a.clear(), b.clear();
        for (const auto& [lo, hi] : runs) {
            offerRun(va, x, ph.data(), lo, hi);
            for (uint32_t i = lo; i < hi; ++i) sc.offer(distance2(x, ph[i].position), i);
        }
        va.finish(), sc.finish();
        ASSERT_EQ(a.size(), b.size()) << "query " << q;
        for (size_t i = 0; i < a.size(); ++i) {
            ASSERT_EQ(std::bit_cast<uint32_t>(a[i].d2), std::bit_cast<uint32_t>(b[i].d2));
            ASSERT_EQ(a[i].slot, b[i].slot) << "query " << q << " entry " << i;
        }
        ASSERT_EQ(std::bit_cast<uint32_t>(va.bound), std::bit_cast<uint32_t>(sc.bound));
    }
}

#if defined(__SSE2__)
TEST(KdTree, VectorLeafLanesOfferEqualTheFilteredScalarLoop) {
    // nearestByKey's leaves: offerBlock offers only the lanes a key kept. The heap must end as a
    // scalar loop's that skips the same photons does, bit for bit.
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> u(-1, 1);
    std::vector<Vec3f> pts;
    for (int i = 0; i < 2000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
    const std::vector<Photon> ph = makePhotons(pts);
    std::vector<PhotonNeighbor> a, b;
    for (int q = 0; q < 3000; ++q) {
        const Vec3f x(u(rng), u(rng), u(rng));
        const uint32_t k = 1 + uint32_t(rng() % 30);
        const float cap = q % 2 ? 0.4f : std::numeric_limits<float>::infinity();
        KnnHeap va{a, k, cap}, sc{b, k, cap};
        a.clear(), b.clear();
        for (int blk = 0; blk < 12; ++blk) {
            const uint32_t i = uint32_t(rng() % (pts.size() - 4));
            const unsigned lanes = unsigned(rng() % 16); // 0 too: no photon offered
            offerBlock(va, x, ph.data(), i, lanes);
            for (unsigned l = 0; l < 4; ++l)
                if (lanes >> l & 1u) sc.offer(distance2(x, ph[i + l].position), i + l);
        }
        va.finish(), sc.finish();
        ASSERT_EQ(a.size(), b.size()) << "query " << q;
        for (size_t i = 0; i < a.size(); ++i) {
            ASSERT_EQ(std::bit_cast<uint32_t>(a[i].d2), std::bit_cast<uint32_t>(b[i].d2));
            ASSERT_EQ(a[i].slot, b[i].slot) << "query " << q << " entry " << i;
        }
    }
}
#endif

TEST(PhotonPacking, HalfRoundTrip) {
    for (float f : {0.0f, 1.0f, -2.5f, 1e-3f, 3.14159f, 60000.0f, 1e-6f, 6.1e-5f}) {
        float g = halfToFloat(floatToHalf(f));
        EXPECT_NEAR(g, f, std::max(std::abs(f) * 4.9e-4f, 6e-8f)) << f;
    }
    EXPECT_TRUE(std::isinf(halfToFloat(floatToHalf(1e6f))));
    // Every half value round-trips exactly.
    for (uint32_t h = 0; h < 0x7c00u; ++h) ASSERT_EQ(floatToHalf(halfToFloat(uint16_t(h))), h);
}

TEST(PhotonPacking, OctahedralRoundTrip) {
    std::mt19937 rng(2);
    std::normal_distribution<float> g(0, 1);
    float worst = 0;
    for (int i = 0; i < 100000; ++i) {
        Vec3f v = normalize(Vec3f(g(rng), g(rng), g(rng)));
        Vec3f w = decodeOctahedral(encodeOctahedral(v));
        worst = std::max(worst, length(v - w));
    }
    for (Vec3f v : {Vec3f(0, 0, 1), Vec3f(0, 0, -1), Vec3f(1, 0, 0), Vec3f(0, -1, 0)})
        worst = std::max(worst, length(v - decodeOctahedral(encodeOctahedral(v))));
    EXPECT_LT(worst, 2e-4f);
}
