// Resource honesty: a scene whose photon maps would not fit the memory limit is refused before
// rendering, with the estimate in the message (gpm render --max-memory-mb, and the server's
// --max-memory-mb); the estimate (engine/memory_estimate.h) bounds what a render reports using.
#include "engine/memory_estimate.h"
#include "tests/robustness/robustness_util.h"
#include "tests/server/test_util.h"

#include <cstdio>
#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

using gpm::test::readAll;
using gpm::test::TempDir;

namespace {

std::string photonScene(uint64_t caustic, uint64_t global, const std::string& integrator = "gpm") {
    return gpm::test::photonScene(integrator, caustic, global, 20, "big_maps");
}

struct CliRun {
    int status = -1;
    std::string err;
    double seconds = 0;
};

CliRun gpmRender(const TempDir& dir, const std::string& yaml, const std::string& extra) {
    std::ofstream(dir.path / "scene.yaml") << yaml;
    std::string cmd = std::string(GPM_BINARY) + " render " + (dir.path / "scene.yaml").string() +
                      " -o " + (dir.path / "out").string() + " " + extra + " >" +
                      (dir.path / "stdout.txt").string() + " 2>" +
                      (dir.path / "stderr.txt").string();
    auto t = std::chrono::steady_clock::now();
    int rc = std::system(cmd.c_str());
    CliRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.err = readAll(dir.path / "stderr.txt");
    return r;
}

} // namespace

TEST(MemoryLimit, CliRefusesPhotonMapsOverMaxMemoryBeforeRendering) {
    TempDir dir{"mem"};
    // 20 M caustic + 20 M global photons: 4336.5 MiB by the estimate.
    CliRun r = gpmRender(dir, photonScene(20'000'000, 20'000'000), "--max-memory-mb 512");
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find("estimated memory"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("MiB"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("exceeds --max-memory-mb 512"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("rendering"), std::string::npos) << "refused before the render starts";
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out" / "big_maps.exr"));
    // Refused before rendering is shown above (no "rendering" line, no image); the time is
    // reported, not asserted.
    std::printf("[ metric ] refused after %.2f s\n", r.seconds);
}

TEST(MemoryLimit, CliRendersASceneUnderTheLimit) {
    TempDir dir{"mem"};
    CliRun r = gpmRender(dir, photonScene(2000, 2000), "--max-memory-mb 512");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir.path / "out" / "big_maps.exr")) << r.err;
}

TEST(MemoryLimit, ServerRefusesOverItsMemoryLimitWithTheEstimate) {
    TempDir dir{"mem"};
    gpm::test::ServerProcess srv((dir.path / "data").string(), {"--max-memory-mb", "256"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(20, 0);
    httplib::MultipartFormDataItems items = {
        {"scene", photonScene(2'000'000, 2'000'000), "scene.yaml", "application/yaml"}};
    auto r = c.Post("/v1/jobs", items);
    ASSERT_TRUE(r);
    EXPECT_GE(r->status, 400) << r->body;
    EXPECT_LT(r->status, 500) << r->body;
    EXPECT_NE(r->body.find("estimated memory"), std::string::npos) << r->body;
    EXPECT_NE(r->body.find("MiB"), std::string::npos) << r->body;
}

TEST(MemoryLimit, EstimateBoundsTheMemoryARenderReports) {
    for (const char* integ : {"pm", "gpm"}) {
        gpm::SceneDesc s = gpm::test::parseScene(photonScene(40'000, 20'000, integ));
        gpm::RenderResult r = gpm::test::renderFinite(s);
        double reported = 0;
        for (auto& e : r.stats.entries())
            if (e.section == "memory" && e.key.rfind("peak_rss", 0) != 0)
                if (auto* v = std::get_if<int64_t>(&e.value)) reported += double(*v);
        const double estimate = double(gpm::estimateMemoryBytes(s));
        std::printf("[          ] %s: reported %.1f MiB of maps, estimate %.1f MiB\n", integ,
                    reported / 1048576.0, estimate / 1048576.0);
        EXPECT_GT(reported, 0.0) << integ << ": the render reports its map memory";
        EXPECT_LE(reported, estimate) << integ << ": the estimate is an upper bound";
    }
}
