// The dashboard in headless Chromium: a scene submitted through the page's own form code renders,
// and the page shows its preview. Skipped when Chromium is not installed.
#include "tests/server/test_util.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <sstream>

namespace fs = std::filesystem;

namespace {

std::string findChromium() {
    for (const char* p :
         {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
        if (fs::exists(p)) return p;
    return "";
}

std::string urlEncode(const std::string& s) {
    std::string out;
    char buf[4];
    for (unsigned char c : s) {
        if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') {
            out += char(c);
        } else {
            std::snprintf(buf, sizeof buf, "%%%02X", c);
            out += buf;
        }
    }
    return out;
}

std::string chromiumCommand(const std::string& chromium, const fs::path& dir,
                            const std::string& url, int budgetMs) {
    return "timeout 90 " + chromium +
           " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
           " --disable-background-networking --disable-component-update"
           " --disable-sync --disable-dev-shm-usage --no-proxy-server --user-data-dir=" +
           (dir / "profile").string() + " --virtual-time-budget=" + std::to_string(budgetMs) +
           " --dump-dom '" + url + "' > " + (dir / "dom.html").string() + " 2> " +
           (dir / "chromium.log").string();
}

} // namespace

TEST(Dashboard, SubmitsASceneAndShowsItsPreview) {
    std::string chromium = findChromium();
    if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh)";
    gpm::test::TempDir dir{"dash"};
    gpm::test::ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    const std::string scene =
        "version: 1\nname: from-the-page\nrender: {integrator: pt, width: 16, height: 16, spp: 2}\n"
        "camera: {from: [0, 1, 3], to: [0, 0, 0]}\nmaterials:\n  white: {type: matte, color: 0.6}\n"
        "lights:\n  - {type: environment, color: 1}\nobjects:\n"
        "  - {type: quad, material: white, vertices: [[-1,0,-1], [-1,0,1], [1,0,1], [1,0,-1]]}\n";
    // The page's "#scene=...&submit=1" runs the same submit code as its button.
    std::string url =
        "http://127.0.0.1:" + std::to_string(port) + "/#scene=" + urlEncode(scene) + "&submit=1";
    fs::path dom = dir.path / "dom.html", err = dir.path / "chromium.log";
    std::string cmd = chromiumCommand(chromium, dir.path, url, 20000);
    int rc = std::system(cmd.c_str());
    std::string html = gpm::test::readAll(dom);
    ASSERT_EQ(rc, 0) << gpm::test::readAll(err);

    // The page really submitted it: the server has one job, named by the scene, succeeded.
    httplib::Client c("127.0.0.1", port);
    auto r = c.Get("/v1/jobs");
    ASSERT_TRUE(r);
    auto list = nlohmann::json::parse(r->body);
    ASSERT_EQ(list["total"], 1) << r->body;
    std::string id = list["jobs"][0]["id"];
    EXPECT_EQ(list["jobs"][0]["name"], "from-the-page");
    EXPECT_EQ(list["jobs"][0]["state"], "succeeded");
    // And the page shows its preview (set once the PNG was fetched) and its stats table.
    EXPECT_NE(html.find("data-loaded=\"1\" data-job=\"" + id + "\""), std::string::npos) << html;
    EXPECT_NE(html.find("<td>rays</td>"), std::string::npos);
    EXPECT_NE(srv.log().find("GET /v1/jobs/" + id + "/preview.png 200"), std::string::npos);
}

// A job split into shards over the server's two render slots, watched from the page: its live
// view follows the events stream, so while the job runs the preview is fetched again after
// each pass event (it changed between two of them) and the passes it shows rise; the page keeps
// what it saw in #liveLog.
TEST(Dashboard, LiveViewShowsARunningJobsPreviewChangingAndItsPassesRising) {
    std::string chromium = findChromium();
    if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (scripts/install_deps.sh)";
    gpm::test::TempDir dir{"dashlive"};
    gpm::test::ServerProcess srv((dir.path / "data").string(), {"--workers", "2"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    // Long enough to be watched: the coordinator writes the preview at most twice a second
    // (kShardPreviewSeconds), so a job that ends within that shows only its final image. The
    // page's budget leaves room for the job on a loaded machine.
    const std::string scene = gpm::test::ptBoxScene(128, 96, 16, "watched");
    std::string text = scene;
    const std::string key = "max_depth: 6}";
    text.replace(text.find(key), key.size(), "max_depth: 6, passes: 16, shard_passes: 1}");
    std::string url =
        "http://127.0.0.1:" + std::to_string(port) + "/#scene=" + urlEncode(text) + "&submit=1";
    int rc = std::system(chromiumCommand(chromium, dir.path, url, 60000).c_str());
    std::string html = gpm::test::readAll(dir.path / "dom.html");
    ASSERT_EQ(rc, 0) << gpm::test::readAll(dir.path / "chromium.log");
    httplib::Client c("127.0.0.1", port);
    auto list = nlohmann::json::parse(c.Get("/v1/jobs")->body);
    ASSERT_EQ(list["total"], 1);
    EXPECT_EQ(list["jobs"][0]["state"], "succeeded");
    const std::string id = list["jobs"][0]["id"];
    const size_t at = html.find("id=\"liveLog\"");
    ASSERT_NE(at, std::string::npos) << html;
    const std::string tag = html.substr(at, html.find('>', at) - at);
    auto attr = [&](const std::string& name) {
        const size_t p = tag.find(name + "=\"");
        if (p == std::string::npos) return std::string();
        const size_t b = p + name.size() + 2;
        return tag.substr(b, tag.find('"', b) - b);
    };
    EXPECT_EQ(attr("data-job"), id) << tag;
    EXPECT_GE(std::atoi(attr("data-preview-changes").c_str()), 2) << tag;
    std::vector<int> passes;
    std::stringstream ss(attr("data-passes"));
    for (std::string p; std::getline(ss, p, ',');) passes.push_back(std::atoi(p.c_str()));
    ASSERT_GE(passes.size(), 2u) << tag;
    for (size_t i = 1; i < passes.size(); ++i) EXPECT_GT(passes[i], passes[i - 1]) << tag;
    EXPECT_EQ(passes.back(), 16) << tag;
}
