// End to end against a real `gpm serve` child process and real (small, pt) renders: submit, poll,
// download and read the EXR; cancel; bad inputs; kill -9 and restart; a bounded load test; the
// gpm submit client.
#include "tests/server/test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <cstdio>
#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>

using nlohmann::json;
namespace fs = std::filesystem;
using gpm::test::ServerProcess;
using gpm::test::TempDir;
using gpm::test::waitUntil;
using gpm::test::countOf;
using gpm::test::firstMessage;

namespace {

std::string scene(int w, int h, int spp, const std::string& name = "e2e",
                  const std::string& extra = "") {
    return gpm::test::ptBoxScene(w, h, spp, name, extra);
}
using gpm::test::kTetraObj;
const std::string kMeshObject = "  - {id: tet, type: mesh, file: meshes/tet.obj, material: wall, "
                                "transform: [{translate: [0.3, 0, 0.3]}]}\n";

json parse(const httplib::Result& r) {
    return r ? json::parse(r->body, nullptr, false) : json::object();
}
// The body, or why there is none (a dead server must fail the test, not crash it).
std::string bodyOf(const httplib::Result& r) {
    return r ? r->body : "no response: " + httplib::to_string(r.error());
}

httplib::Client client(int port, const std::string& token = "") {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);
    c.set_connection_timeout(5, 0);
    if (!token.empty()) c.set_bearer_token_auth(token);
    return c;
}

std::string stateOf(httplib::Client& c, const std::string& id) {
    auto r = c.Get("/v1/jobs/" + id);
    if (!r || r->status != 200) return "";
    return parse(r).value("state", "");
}

bool waitFinal(httplib::Client& c, const std::string& id, double seconds) {
    return waitUntil(
        [&] {
            std::string s = stateOf(c, id);
            return s == "succeeded" || s == "failed" || s == "canceled";
        },
        seconds);
}

} // namespace

TEST(EndToEnd, SubmitWithAMeshPollDownloadAndReadTheExr) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    auto c = client(port);
    httplib::MultipartFormDataItems items = {
        {"scene", scene(32, 24, 4, "with-mesh", kMeshObject), "scene.yaml", "application/yaml"},
        {"file", kTetraObj, "meshes/tet.obj", "application/octet-stream"}};
    auto r = c.Post("/v1/jobs", items);
    ASSERT_TRUE(r);
    ASSERT_TRUE(r && r->status == 202) << bodyOf(r);
    std::string id = parse(r)["id"];
    ASSERT_TRUE(waitFinal(c, id, 60));
    json job = parse(c.Get("/v1/jobs/" + id));
    ASSERT_EQ(job["state"], "succeeded") << job.dump(2) << c.Get("/v1/jobs/" + id + "/log")->body;
    EXPECT_EQ(job["name"], "with-mesh");
    EXPECT_EQ(job["attempts"], 1);
    EXPECT_EQ(job["progress"]["fraction"], 1.0);

    auto exr = c.Get("/v1/jobs/" + id + "/image.exr");
    ASSERT_EQ(exr->status, 200);
    EXPECT_EQ(exr->get_header_value("Content-Type"), "image/x-exr");
    fs::path exrPath = dir.path / "got.exr";
    std::ofstream(exrPath, std::ios::binary) << exr->body;
    OIIO::ImageBuf img(exrPath.string());
    ASSERT_TRUE(img.read(0, 0, true, OIIO::TypeDesc::FLOAT)) << img.geterror();
    EXPECT_EQ(img.spec().width, 32);
    EXPECT_EQ(img.spec().height, 24);
    ASSERT_GE(img.spec().nchannels, 3);
    auto pcs = OIIO::ImageBufAlgo::computePixelStats(img);
    for (size_t ch = 0; ch < 3; ++ch) {
        EXPECT_EQ(pcs.nancount[ch], 0u);
        EXPECT_EQ(pcs.infcount[ch], 0u);
        EXPECT_GT(pcs.avg[ch], 0.0f) << "a lit box is not black";
    }
    auto png = c.Get("/v1/jobs/" + id + "/preview.png");
    ASSERT_EQ(png->status, 200);
    EXPECT_EQ(png->body.substr(1, 3), "PNG");

    json stats = parse(c.Get("/v1/jobs/" + id + "/stats"));
    EXPECT_GT(stats["stats"]["counts"]["rays"].get<double>(), 32 * 24 * 4 - 1);
    EXPECT_EQ(stats["stats"]["scene"]["width"], 32);
    EXPECT_TRUE(stats["stats"]["phases"].contains("render_s"));
    // The real engine's stats in the summary (a pt render: no photon columns) and the long form.
    auto csv = c.Get("/v1/jobs/" + id + "/stats", {{"Accept", "text/csv"}});
    EXPECT_NE(csv->body.find("\n" + job["name"].get<std::string>() + ",pt,,,"), std::string::npos)
        << csv->body;
    auto md = c.Get("/v1/jobs/" + id + "/stats?format=md&form=long");
    EXPECT_NE(md->body.find(" | counts | rays | "), std::string::npos) << md->body;
    auto metrics = c.Get("/metrics")->body;
    EXPECT_NE(metrics.find("gpm_jobs{state=\"succeeded\"} 1"), std::string::npos) << metrics;
    EXPECT_EQ(metrics.find("gpm_rays_per_second 0\n"), std::string::npos) << metrics;
    EXPECT_EQ(srv.kill(SIGTERM), 0) << srv.log();
    EXPECT_NE(srv.log().find("http POST /v1/jobs 202"), std::string::npos);
    EXPECT_NE(srv.log().find("running -> succeeded"), std::string::npos);
}

TEST(EndToEnd, CancelStopsARunningRender) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    auto c = client(port);
    auto r = c.Post("/v1/jobs", scene(256, 256, 4000, "long"), "application/yaml");
    ASSERT_TRUE(r && r->status == 202) << bodyOf(r);
    std::string id = parse(r)["id"];
    ASSERT_TRUE(waitUntil([&] { return stateOf(c, id) == "running"; }, 20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300)); // well inside the render
    auto t0 = std::chrono::steady_clock::now();
    auto cr = c.Post("/v1/jobs/" + id + "/cancel", "", "text/plain");
    EXPECT_EQ(cr->status, 202) << cr->body;
    ASSERT_TRUE(waitFinal(c, id, 60));
    EXPECT_EQ(stateOf(c, id), "canceled");
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Stopped mid-render: canceled, not succeeded (the render alone takes minutes; the wait only
    // catches a hang). The latency against the one-second contract is reported, not asserted.
    std::printf("[ metric ] cancel took %.3f s\n", dt);
    std::string log = c.Get("/v1/jobs/" + id + "/log")->body;
    EXPECT_NE(log.find("attempt 1 started"), std::string::npos) << log;
    EXPECT_NE(log.find("canceled by request"), std::string::npos) << log;
    EXPECT_EQ(c.Get("/v1/jobs/" + id + "/image.exr")->status, 404);

    // A per-job time limit stops the render too, and fails the job with the reason.
    r = c.Post("/v1/jobs?time_limit=0.5", scene(256, 256, 4000, "timed"), "application/yaml");
    ASSERT_TRUE(r && r->status == 202) << bodyOf(r);
    std::string timed = parse(r)["id"];
    ASSERT_TRUE(waitFinal(c, timed, 60));
    json job = parse(c.Get("/v1/jobs/" + timed));
    EXPECT_EQ(job["state"], "failed");
    EXPECT_EQ(job["error"], "time limit of 0.5 s exceeded");
}

TEST(EndToEnd, BadInputsGetTheir4xxAndAJsonReason) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string(), {"--token", "tok-e2e", "--max-body-mb", "1"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    auto c = client(port, "tok-e2e");
    // Malformed YAML: located.
    auto r =
        c.Post("/v1/jobs", "version: 1\nrender: {integrator: pt, width: [\n", "application/yaml");
    ASSERT_TRUE(r && r->status == 400) << bodyOf(r);
    json e = parse(r)["errors"][0];
    EXPECT_EQ(e["file"], "scene.yaml");
    EXPECT_GT(e["line"].get<int>(), 0);
    // Unknown key: located with its key path.
    std::string typo = scene(8, 8, 1);
    typo.replace(typo.find("spp:"), 4, "sps:");
    r = c.Post("/v1/jobs", typo, "application/yaml");
    ASSERT_TRUE(r && r->status == 400) << bodyOf(r);
    e = parse(r)["errors"][0];
    EXPECT_EQ(e["line"], 3);
    EXPECT_NE(e["path"].get<std::string>().find("render"), std::string::npos) << e.dump();
    // A mesh path that climbs out of the upload.
    r = c.Post("/v1/jobs",
               scene(8, 8, 1, "escape",
                     "  - {type: mesh, file: ../../../../etc/passwd, material: wall}\n"),
               "application/yaml");
    ASSERT_TRUE(r && r->status == 400) << bodyOf(r);
    EXPECT_FALSE(firstMessage(r).empty());
    // Over the spp limit.
    r = c.Post("/v1/jobs", scene(8, 8, 100000), "application/yaml");
    EXPECT_EQ(r->status, 422) << r->body;
    // A huge body: refused by Content-Length before it is sent.
    std::string resp = gpm::test::rawRequest(
        port, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer tok-e2e\r\n"
              "Content-Type: application/yaml\r\nContent-Length: 5000000000\r\n\r\nversion: 1\n");
    EXPECT_NE(resp.find(" 413 "), std::string::npos) << resp;
    EXPECT_NE(resp.find("\"errors\""), std::string::npos) << resp;
    // A bogus job id.
    r = c.Get("/v1/jobs/j0123456789abcdef");
    EXPECT_EQ(r->status, 404);
    EXPECT_NE(firstMessage(r).find("no job"), std::string::npos);
    // A wrong token, and none.
    auto wrong = client(port, "not-it");
    r = wrong.Get("/v1/jobs");
    EXPECT_EQ(r->status, 401);
    EXPECT_EQ(firstMessage(r), "wrong bearer token");
    EXPECT_EQ(client(port).Post("/v1/jobs", scene(8, 8, 1), "application/yaml")->status, 401);
    EXPECT_EQ(parse(c.Get("/v1/jobs"))["total"], 0) << "nothing bad was queued";

    // Without a token the server will not bind beyond loopback.
    TempDir other{"e2e"};
    ServerProcess open((other.path / "data").string(), {"--host", "0.0.0.0"});
    EXPECT_EQ(open.start(10), 0);
    EXPECT_NE(open.log().find("refusing to listen on 0.0.0.0 without a token"), std::string::npos)
        << open.log();
}

TEST(EndToEnd, KillNineDuringARenderThenRestartLosesAndDuplicatesNothing) {
    TempDir dir{"e2e"};
    std::string data = (dir.path / "data").string();
    ServerProcess srv(data);
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    std::vector<std::string> ids;
    {
        auto c = client(port);
        // The first is long enough to be killed mid-render; the rest wait behind it.
        auto r = c.Post("/v1/jobs?priority=10", scene(160, 160, 96, "victim"), "application/yaml");
        ASSERT_TRUE(r && r->status == 202) << bodyOf(r);
        ids.push_back(parse(r)["id"]);
        for (int i = 0; i < 4; ++i) {
            r = c.Post("/v1/jobs", scene(16, 16, 2, "small" + std::to_string(i)),
                       "application/yaml");
            ASSERT_TRUE(r && r->status == 202) << bodyOf(r);
            ids.push_back(parse(r)["id"]);
        }
        ASSERT_TRUE(waitUntil([&] { return stateOf(c, ids[0]) == "running"; }, 20));
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        ASSERT_EQ(stateOf(c, ids[0]), "running") << "the render finished too fast to be killed";
    }
    srv.kill(SIGKILL);
    port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    auto c = client(port);
    for (auto& id : ids) ASSERT_TRUE(waitFinal(c, id, 90)) << id;
    json list = parse(c.Get("/v1/jobs?limit=100"));
    EXPECT_EQ(list["total"], int(ids.size())) << "none lost, none added";
    std::set<std::string> seen;
    for (auto& j : list["jobs"]) {
        EXPECT_EQ(j["state"], "succeeded") << j.dump(2);
        EXPECT_TRUE(seen.insert(j["id"].get<std::string>()).second);
        std::string log = c.Get("/v1/jobs/" + j["id"].get<std::string>() + "/log")->body;
        EXPECT_EQ(countOf(log, "outputs written"), 1) << "succeeded exactly once:\n" << log;
    }
    json victim = parse(c.Get("/v1/jobs/" + ids[0]));
    EXPECT_EQ(victim["attempts"], 2) << "killed once, then run again";
    EXPECT_EQ(c.Get("/v1/jobs/" + ids[0] + "/image.exr")->status, 200);
    EXPECT_NE(srv.log().find("were running when the server last stopped"), std::string::npos);
}

TEST(EndToEnd, LoadFiftyClientsTwoHundredJobs) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string(), {"--workers", "2"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    const int clients = 50, perClient = 4;
    std::mutex mutex;
    std::vector<double> latencies;
    std::vector<std::string> ids;
    std::atomic<int> failures{0};
    auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int t = 0; t < clients; ++t)
        threads.emplace_back([&, t] {
            auto c = client(port);
            for (int k = 0; k < perClient; ++k) {
                std::string name = "load-" + std::to_string(t) + "-" + std::to_string(k);
                httplib::Headers h = {{"Idempotency-Key", name}};
                auto s0 = std::chrono::steady_clock::now();
                auto r = c.Post("/v1/jobs", h, scene(8, 8, 1, name), "application/yaml");
                for (int retry = 0; retry < 3 && (!r || r->status >= 500); ++retry)
                    r = c.Post("/v1/jobs", h, scene(8, 8, 1, name), "application/yaml");
                double dt =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
                std::lock_guard lk(mutex);
                if (!r || r->status != 202) {
                    failures++;
                    continue;
                }
                latencies.push_back(dt);
                ids.push_back(parse(r)["id"]);
            }
        });
    for (auto& th : threads) th.join();
    double submitted = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(failures, 0);
    ASSERT_EQ(ids.size(), size_t(clients * perClient));
    auto c = client(port);
    ASSERT_TRUE(waitUntil(
        [&] {
            auto r = c.Get("/v1/jobs?state=succeeded&limit=1");
            return r && parse(r)["total"] == clients * perClient;
        },
        150))
        << c.Get("/metrics")->body;
    double all = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::set<std::string> unique(ids.begin(), ids.end());
    EXPECT_EQ(unique.size(), ids.size()) << "no duplicated jobs";
    EXPECT_EQ(parse(c.Get("/v1/jobs?limit=1"))["total"], clients * perClient);
    std::sort(latencies.begin(), latencies.end());
    auto pct = [&](double p) { return latencies[size_t(p * double(latencies.size() - 1))]; };
    std::printf("[ metric ] load: %d clients, %zu jobs; submission latency p50 %.1f ms, p99 %.1f "
                "ms; submitted in %.2f s; all done in %.2f s = %.0f jobs/min\n",
                clients, ids.size(), pct(0.5) * 1e3, pct(0.99) * 1e3, submitted, all,
                double(ids.size()) / all * 60);
}

TEST(EndToEnd, GpmSubmitUploadsMeshesWaitsAndDownloads) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string());
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    fs::create_directories(dir.path / "in" / "meshes");
    std::ofstream(dir.path / "in" / "meshes" / "tet.obj") << kTetraObj;
    std::ofstream(dir.path / "in" / "s.yaml") << scene(24, 24, 2, "cli-scene", kMeshObject);
    std::string url = "http://127.0.0.1:" + std::to_string(port);
    std::string cmd = std::string(GPM_BINARY) + " submit " + (dir.path / "in" / "s.yaml").string() +
                      " --server " + url + " --wait -q -o " + (dir.path / "out").string() + " > " +
                      (dir.path / "submit.log").string() + " 2>&1";
    int rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << gpm::test::readAll(dir.path / "submit.log");
    for (const char* f :
         {"cli-scene.exr", "cli-scene.png", "cli-scene.stats.json", "cli-scene.stats.md"})
        EXPECT_TRUE(fs::exists(dir.path / "out" / f)) << f;

    // A catalog through the same client: one job per item, a contact sheet and one table.
    std::ofstream(dir.path / "in" / "cat.yaml")
        << "catalog: spp-study\nbase: s.yaml\nmatrix:\n  render.spp: [1, 2]\n";
    cmd = std::string(GPM_BINARY) + " submit " + (dir.path / "in" / "cat.yaml").string() +
          " --server " + url + " -q -o " + (dir.path / "cat").string() + " > " +
          (dir.path / "cat.log").string() + " 2>&1";
    rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << gpm::test::readAll(dir.path / "cat.log");
    int exrs = 0;
    for (auto& e : fs::directory_iterator(dir.path / "cat"))
        exrs += e.path().extension() == ".exr" ? 1 : 0;
    EXPECT_EQ(exrs, 2);
    OIIO::ImageBuf sheet((dir.path / "cat" / "spp-study.contact.png").string());
    ASSERT_TRUE(sheet.read()) << sheet.geterror();
    EXPECT_GT(sheet.spec().width, 100);
    std::string table = gpm::test::readAll(dir.path / "cat" / "spp-study.table.md");
    EXPECT_EQ(countOf(table, "| succeeded |"), 2) << table;

    // A catalog whose base scene (and its mesh) sit in a subfolder.
    fs::create_directories(dir.path / "in" / "sub" / "meshes");
    std::ofstream(dir.path / "in" / "sub" / "meshes" / "tet.obj") << kTetraObj;
    std::ofstream(dir.path / "in" / "sub" / "b.yaml") << scene(16, 16, 1, "sub-base", kMeshObject);
    std::ofstream(dir.path / "in" / "subcat.yaml")
        << "catalog: sub-study\nbase: sub/b.yaml\nmatrix:\n  render.seed: [1]\n";
    cmd = std::string(GPM_BINARY) + " submit " + (dir.path / "in" / "subcat.yaml").string() +
          " --server " + url + " -q -o " + (dir.path / "subcat").string() + " > " +
          (dir.path / "subcat.log").string() + " 2>&1";
    rc = std::system(cmd.c_str());
    EXPECT_EQ(rc, 0) << gpm::test::readAll(dir.path / "subcat.log");

    // A bad scene: exit status 2 and a located error, nothing submitted.
    std::ofstream(dir.path / "in" / "bad.yaml")
        << "version: 1\nrender: {integrator: pt, spp: -3}\n";
    cmd = std::string(GPM_BINARY) + " submit " + (dir.path / "in" / "bad.yaml").string() +
          " --server " + url + " > " + (dir.path / "bad.log").string() + " 2>&1";
    rc = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2) << gpm::test::readAll(dir.path / "bad.log");
    EXPECT_NE(gpm::test::readAll(dir.path / "bad.log").find("bad.yaml:2:"), std::string::npos)
        << gpm::test::readAll(dir.path / "bad.log");
}

TEST(EndToEnd, GpmSubmitSendsTheToken) {
    TempDir dir{"e2e"};
    ServerProcess srv((dir.path / "data").string(), {"--token", "cli-secret"});
    int port = srv.start();
    ASSERT_GT(port, 0) << srv.log();
    std::ofstream(dir.path / "s.yaml") << scene(8, 8, 1, "tokened");
    std::string base = std::string(GPM_BINARY) + " submit " + (dir.path / "s.yaml").string() +
                       " --server http://127.0.0.1:" + std::to_string(port) + " -q";
    std::string log = (dir.path / "submit.log").string();
    int rc = std::system((base + " > " + log + " 2>&1").c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 1) << gpm::test::readAll(log);
    EXPECT_NE(gpm::test::readAll(log).find("missing bearer token"), std::string::npos)
        << gpm::test::readAll(log);
    rc = std::system(("GPM_TOKEN=cli-secret " + base + " --wait > " + log + " 2>&1").c_str());
    EXPECT_EQ(rc, 0) << gpm::test::readAll(log);
    EXPECT_NE(gpm::test::readAll(log).find("succeeded"), std::string::npos);
}
