// The photon kd-tree against nanoflann on the same 1M points: build time and k-NN (N = 50)
// queries per second, single-threaded, on a volume (uniform cube) and a surface point set (photons
// lie on surfaces). Run: build/benchmarks/kdtree_bench
#include "engine/photon_map/kd_tree.h"

#include <benchmark/benchmark.h>
#include <nanoflann.hpp>
#include <tbb/global_control.h>

#include <limits>
#include <random>

using namespace gpm;

namespace {

constexpr size_t kPoints = 1000000;
constexpr uint32_t kK = 50;

// kind 0: uniform in the unit cube; kind 1: on the faces of a unit box and a floor (surfaces).
std::vector<Vec3f> makePoints(int kind, size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<Vec3f> pts;
    pts.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        if (kind == 0) {
            pts.emplace_back(u(rng), u(rng), u(rng));
        } else {
            int face = int(u(rng) * 7) % 7;
            float a = u(rng), b = u(rng);
            switch (face) {
            case 0:
                pts.emplace_back(a * 4 - 2, 0.0f, b * 4 - 2);
                break; // floor
            case 1:
                pts.emplace_back(0.0f, a, b);
                break;
            case 2:
                pts.emplace_back(1.0f, a, b);
                break;
            case 3:
                pts.emplace_back(a, 0.001f, b);
                break;
            case 4:
                pts.emplace_back(a, 1.0f, b);
                break;
            case 5:
                pts.emplace_back(a, b, 0.0f);
                break;
            default:
                pts.emplace_back(a, b, 1.0f);
                break;
            }
        }
    }
    return pts;
}

std::vector<Photon> toPhotons(const std::vector<Vec3f>& pts) {
    std::vector<Photon> ph(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        ph[i] = Photon{};
        ph[i].position = pts[i];
        ph[i].index = uint32_t(i);
    }
    return ph;
}

// Queries near the data: data points jittered slightly.
std::vector<Vec3f> makeQueries(const std::vector<Vec3f>& pts, size_t n) {
    std::mt19937 rng(99);
    std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
    std::normal_distribution<float> g(0, 0.002f);
    std::vector<Vec3f> q;
    for (size_t i = 0; i < n; ++i) q.push_back(pts[pick(rng)] + Vec3f(g(rng), g(rng), g(rng)));
    return q;
}

struct Cloud {
    const std::vector<Vec3f>* pts;
    size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(size_t i, size_t d) const { return (&(*pts)[i].x)[d]; }
    template <class Bbox> bool kdtree_get_bbox(Bbox&) const { return false; }
};
using NanoTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>,
                                                     Cloud, 3, uint32_t>;

const std::vector<Vec3f>& points(int kind) {
    static std::vector<Vec3f> sets[2] = {makePoints(0, kPoints, 1), makePoints(1, kPoints, 2)};
    return sets[kind];
}

void BM_BuildOurs(benchmark::State& state) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    auto ph = toPhotons(points(int(state.range(0))));
    for (auto _ : state) {
        PhotonKdTree tree(ph, uint32_t(state.range(1)));
        benchmark::DoNotOptimize(tree.photons().data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kPoints));
}

void BM_BuildNanoflann(benchmark::State& state) {
    Cloud cloud{&points(int(state.range(0)))};
    for (auto _ : state) {
        NanoTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(size_t(state.range(1))));
        benchmark::DoNotOptimize(&tree);
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(kPoints));
}

void BM_KnnOurs(benchmark::State& state) {
    const auto& pts = points(int(state.range(0)));
    PhotonKdTree tree(toPhotons(pts), uint32_t(state.range(1)));
    auto queries = makeQueries(pts, 4096);
    std::vector<PhotonNeighbor> out;
    out.reserve(kK);
    size_t i = 0;
    double found = 0;
    for (auto _ : state) {
        found += double(
            tree.nearest(queries[i++ & 4095], kK, std::numeric_limits<float>::infinity(), out));
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["found"] = found / double(state.iterations());
}

void BM_KnnNanoflann(benchmark::State& state) {
    const auto& pts = points(int(state.range(0)));
    Cloud cloud{&pts};
    NanoTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(size_t(state.range(1))));
    auto queries = makeQueries(pts, 4096);
    std::vector<uint32_t> idx(kK);
    std::vector<float> dist(kK);
    size_t i = 0;
    double found = 0;
    for (auto _ : state) {
        const Vec3f& q = queries[i++ & 4095];
        found += double(tree.knnSearch(&q.x, kK, idx.data(), dist.data()));
        benchmark::DoNotOptimize(idx.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["found"] = found / double(state.iterations());
}

// Args: {point set (0 volume, 1 surface), leaf size}.
void leafArgs(benchmark::internal::Benchmark* b) {
    for (int kind : {0, 1})
        for (int leaf : {1, 6, 10, 16}) b->Args({kind, leaf});
}

} // namespace

BENCHMARK(BM_BuildOurs)->Apply(leafArgs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildNanoflann)->Apply(leafArgs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KnnOurs)->Apply(leafArgs);
BENCHMARK(BM_KnnNanoflann)->Apply(leafArgs);

BENCHMARK_MAIN();
