// `gpm catalog` resumability and the study and reproduce commands, run through the real binary
// on tiny scenes.
#include "experiments/run_check.h"
#include "tests/experiments/tiny_scene.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

fs::path batchDir(const std::string& name) {
    fs::path p =
        fs::temp_directory_path() / ("gpm_batch_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

int run(const std::string& args, const fs::path& log) {
    std::string cmd = std::string(GPM_BINARY) + " " + args + " >" + log.string() + " 2>&1";
    int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

size_t count(const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
    return n;
}

void writeTinyScene(const fs::path& d) {
    std::ofstream(d / "base.yaml")
        << gpm::test::tinyScene("{integrator: pt, width: 16, height: 16, spp: 2}");
}

} // namespace

TEST(CatalogCommand, RerunSkipsCompleteItemsAndRedoesBrokenOnes) {
    fs::path d = batchDir("catalog");
    writeTinyScene(d);
    std::ofstream(d / "two.yaml") << "catalog: two\nbase: base.yaml\nmatrix:\n"
                                     "  ball.radius: [0.2, 0.3]\n";
    fs::path out = d / "out";
    ASSERT_EQ(run("catalog " + (d / "two.yaml").string() + " -o " + out.string(), d / "1.log"), 0)
        << gpm::test::readAll(d / "1.log");
    std::string log1 = gpm::test::readAll(d / "1.log");
    EXPECT_EQ(count(log1, "complete, skipped"), 0u) << log1;
    EXPECT_TRUE(fs::exists(out / "two.contact.png"));
    // The summary table: a row per item named by its matrix value, the value as a column.
    std::string csv = gpm::test::readAll(out / "two.table.csv");
    EXPECT_EQ(count(csv, "\n"), 3u) << csv; // header + 2 items
    EXPECT_EQ(csv.rfind("item,ball.radius,integrator,", 0), 0u) << csv;
    EXPECT_NE(csv.find("\nradius=0.2,0.2,pt,"), std::string::npos) << csv;
    EXPECT_NE(gpm::test::readAll(out / "two.table.md").find("| radius=0.3 | 0.3 | pt |"),
              std::string::npos);
    EXPECT_TRUE(fs::exists(out / "radius=0.2.exr"));

    // Second run: both complete.
    ASSERT_EQ(run("catalog " + (d / "two.yaml").string() + " -o " + out.string(), d / "2.log"), 0);
    EXPECT_EQ(count(gpm::test::readAll(d / "2.log"), "complete, skipped"), 2u)
        << gpm::test::readAll(d / "2.log");

    // Truncate one item's EXR and change nothing else: only that item renders again.
    std::vector<fs::path> exrs;
    for (auto& e : fs::directory_iterator(out))
        if (e.path().extension() == ".exr") exrs.push_back(e.path());
    ASSERT_EQ(exrs.size(), 2u);
    fs::resize_file(exrs[0], 100);
    ASSERT_EQ(run("catalog " + (d / "two.yaml").string() + " -o " + out.string(), d / "3.log"), 0);
    std::string log3 = gpm::test::readAll(d / "3.log");
    EXPECT_EQ(count(log3, "complete, skipped"), 1u) << log3;
    EXPECT_EQ(count(log3, ": done ("), 1u) << log3;

    // A changed setting (--spp) changes the scene hash: both render again.
    ASSERT_EQ(run("catalog " + (d / "two.yaml").string() + " -o " + out.string() + " --spp 3",
                  d / "4.log"),
              0);
    EXPECT_EQ(count(gpm::test::readAll(d / "4.log"), "complete, skipped"), 0u);
    fs::remove_all(d);
}

TEST(CatalogCommand, InvalidItemsAreAllReportedAndNothingRenders) {
    fs::path d = batchDir("badcatalog");
    writeTinyScene(d);
    std::ofstream(d / "bad.yaml") << "catalog: bad\nbase: base.yaml\nmatrix:\n"
                                     "  ball.material: [glas, floor, wood]\n";
    fs::path out = d / "out";
    EXPECT_EQ(run("catalog " + (d / "bad.yaml").string() + " -o " + out.string(), d / "b.log"), 2);
    std::string log = gpm::test::readAll(d / "b.log");
    EXPECT_NE(log.find("glas"), std::string::npos) << log;
    EXPECT_NE(log.find("wood"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out / "bad.contact.png"));
    fs::remove_all(d);
}

// The study itself is tested in-process (experiments_run_test.cpp); here the command's wiring:
// options reach the study, the page goes to stdout, bad input exits 2.
TEST(StudyCommand, ParsesOptionsAndWritesThePage) {
    fs::path d = batchDir("study");
    writeTinyScene(d);
    fs::path out = d / "out";
    ASSERT_EQ(run("study " + (d / "base.yaml").string() +
                      " --methods pt --budgets 1,2 --reference-spp 4 -o " + out.string(),
                  d / "s.log"),
              0)
        << gpm::test::readAll(d / "s.log");
    std::string log = gpm::test::readAll(d / "s.log");
    EXPECT_NE(log.find("# Study: tiny"), std::string::npos) << log;
    EXPECT_NE(log.find("reference: pt 4 spp"), std::string::npos) << log;
    EXPECT_EQ(count(gpm::test::readAll(out / "study.csv"), "\n"), 3u);
    EXPECT_TRUE(fs::exists(out / "study.json"));
    EXPECT_EQ(run("study " + (d / "base.yaml").string() + " --methods pt,xx -o " + out.string(),
                  d / "bad.log"),
              2);
    EXPECT_NE(gpm::test::readAll(d / "bad.log").find("gpm: --methods: unknown method \"xx\""),
              std::string::npos)
        << gpm::test::readAll(d / "bad.log");
    fs::remove_all(d);
}

// `gpm reproduce` end to end on the light-leakage experiment at a tenth of its size: the page has
// Table 5.1 with the dissertation's times, the machine, and a measured leak finding (PM leaks,
// GPM's right room is exactly black).
TEST(ReproduceCommand, LeakExperimentWritesTableAndMeasuredFinding) {
    fs::path d = batchDir("reproduce");
    fs::path out = d / "out";
    ASSERT_EQ(run("reproduce -o " + out.string() + " --scale 0.1 --pt-spp 4 --scenes " +
                      std::string(GPM_SOURCE_DIR) + "/scenes/dissertation --only " +
                      "rooms_pm,rooms_gpm,rooms_pm_leak,rooms_gpm_leak,rooms_pt_leak",
                  d / "r.log"),
              0)
        << gpm::test::readAll(d / "r.log");
    std::string md = gpm::test::readAll(out / "results.md");
    EXPECT_NE(md.find("## Table 5.1"), std::string::npos) << md;
    EXPECT_NE(md.find("272.1"), std::string::npos) << "the dissertation's two-room PM time";
    EXPECT_NE(md.find("machine"), std::string::npos);
    EXPECT_NE(md.find("| rooms_gpm_leak | 0 |"), std::string::npos) << md;
    size_t f = md.find("Finding (PM leaks, GPM does not)");
    ASSERT_NE(f, std::string::npos) << md;
    std::string finding = md.substr(f, md.find('\n', f) - f);
    EXPECT_NE(finding.find("GPM's 0"), std::string::npos) << finding;
    EXPECT_NE(finding.find(": holds."), std::string::npos) << finding;
    EXPECT_TRUE(fs::exists(out / "results"));
    EXPECT_TRUE(fs::exists(out / "results.json"));
    fs::remove_all(d);
}

// `gpm render --adaptive` writes the samples layer's heat map next to the image and says how the
// samples were spread; --no-adaptive overrides a time limit's default.
TEST(RenderCommand, AdaptiveFlagsWriteTheSampleMapOrNot) {
    fs::path d = batchDir("adaptive");
    writeTinyScene(d);
    const std::string scene = (d / "base.yaml").string();
    ASSERT_EQ(run("render " + scene + " -o " + (d / "a").string() + " --passes 4 --adaptive",
                  d / "a.log"),
              0)
        << gpm::test::readAll(d / "a.log");
    EXPECT_TRUE(fs::exists(d / "a" / "tiny.samples.png")) << gpm::test::readAll(d / "a.log");
    EXPECT_NE(gpm::test::readAll(d / "a.log").find("adaptive sampling: "), std::string::npos);
    ASSERT_EQ(run("render " + scene + " -o " + (d / "u").string() +
                      " --passes 4 --time-limit 600 --no-adaptive",
                  d / "u.log"),
              0)
        << gpm::test::readAll(d / "u.log");
    EXPECT_TRUE(fs::exists(d / "u" / "tiny.exr"));
    EXPECT_FALSE(fs::exists(d / "u" / "tiny.samples.png"));
    fs::remove_all(d);
}
