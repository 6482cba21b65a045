// The group build is parallel (boundaries, trees, the grid's classification by group and by rows
// of cells): it must give the same groups, boundaries and grid for any thread count, and the
// grid's run-skipping classification must equal its scan of every outline edge.
#include "engine/grouping/grouped_map.h"
#include "engine/integrators/gpm/gpm_integrator.h"
#include "sceneformat/parser.h"
#include "tests/grouping/traced_caustic.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <memory>
#include <string>

using namespace gpm;

namespace {
template <typename T> bool sameBits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <typename T> bool sameVector(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every field of every group, the grid, the shared tree and the per-group tables, bit for bit.
void expectSameBuild(const GroupedPhotonMap& a, const GroupedPhotonMap& b, int threads) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    ASSERT_EQ(a.groups().size(), b.groups().size());
    size_t differing = 0;
    for (size_t i = 0; i < a.groups().size(); ++i) {
        const PhotonGroup& x = a.groups()[i];
        const PhotonGroup& y = b.groups()[i];
        const bool same =
            x.sourceGroup == y.sourceGroup && sameBits(x.center, y.center) &&
            sameBits(x.radius, y.radius) && sameBits(x.normal, y.normal) &&
            x.boundary.sameAs(y.boundary) && sameVector(x.tree.photons(), y.tree.photons()) &&
            sameBits(x.boxMin, y.boxMin) && sameBits(x.boxMax, y.boxMax) &&
            sameBits(x.moments, y.moments) && sameBits(x.outlineReach, y.outlineReach) &&
            sameBits(x.flux, y.flux) && sameBits(x.flat, y.flat);
        if (!same && differing++ < 5) ADD_FAILURE() << "group " << i << " differs";
    }
    EXPECT_EQ(differing, 0u);
    EXPECT_TRUE(a.grid().sameAs(b.grid()));
    EXPECT_TRUE(sameVector(a.sharedTree().photons(), b.sharedTree().photons()));
    EXPECT_TRUE(sameVector(a.slotGroups(), b.slotGroups()));
    EXPECT_TRUE(sameVector(a.groupDensities(), b.groupDensities()));
    EXPECT_TRUE(sameVector(a.absorbedNoise(), b.absorbedNoise()));
    EXPECT_EQ(a.photonCount(), b.photonCount());
    EXPECT_TRUE(sameBits(a.maxRadius(), b.maxRadius()));
}
} // namespace

TEST(ParallelGroupBuild, SameGroupsBoundariesAndGridForAnyThreadCount) {
    // The diamond test's caustic (scenes/brilliant.yaml) at a reduced photon count.
    SceneParseResult r = parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/brilliant.yaml");
    ASSERT_TRUE(r.ok());
    SceneDesc desc = *r.scene;
    desc.render.photons.caustic = test::sanitized() ? 20000 : 100000;
    SpectralContext sc;
    sc.mode = ColorMode::Spectral; // as `spectral: auto` decides for the dispersive diamond
    Scene scene(desc, sc);
    const PhotonPassResult pass = gpm::testing::traceCausticWithHistories(scene, desc);
    auto buildWith = [&](int threads, GroupedPhotonMap& out) {
        // Allow more workers than this machine's cores, so 4 threads really run.
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
        tbb::task_arena(threads).execute([&] {
            buildGroupedMap(pass.caustic, scene, desc.render.grouping, RenderControl{}, out,
                            desc.render.photons.nearest);
        });
    };
    GroupedPhotonMap serial;
    buildWith(1, serial);
    // A map worth comparing: about one group per 40 photons here, so at least one per 100.
    ASSERT_GT(serial.groups().size(), size_t(desc.render.photons.caustic / 100));
    EXPECT_GT(serial.gridEntries(), serial.groups().size());
    EXPECT_FALSE(serial.absorbedNoise().empty());
    for (int threads : {2, 4}) {
        GroupedPhotonMap parallel;
        buildWith(threads, parallel);
        expectSameBuild(serial, parallel, threads);
    }
    // The grid's classification skips runs of far outline edges, folds the sub-cells' distances
    // two at a time and makes one boundary test per joined set of cells or sub-cells; the
    // reference scans every edge for every point and tests every point, on one thread.
    GroupGrid exhaustive;
    tbb::task_arena(1).execute(
        [&] { exhaustive.build(serial.groups(), serial.settings().gridCellsPerGroup, true); });
    EXPECT_TRUE(exhaustive.sameAs(serial.grid()));
    EXPECT_GT(serial.gridInsideEntries(), 0u);
}
