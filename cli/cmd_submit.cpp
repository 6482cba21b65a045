// `gpm submit FILE --server URL [--wait] [-o DIR] [--token T]`: sends a scene (or a catalog) with
// the mesh files it references to a job server, optionally follows it with a progress bar and
// downloads the EXR, PNG and statistics.
#include "cli/commands.h"
#include "core/files.h"
#include "sceneformat/parser.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <thread>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gpm::cli {
namespace {

struct SubmitArgs {
    std::string file;
    std::string server = "http://127.0.0.1:8080";
    std::string token;
    std::string outDir;
    std::string name;
    int priority = 0;
    bool wait = false;
    bool quiet = false;
    double timeout = 0; // seconds to wait; 0 = forever
};

void printServerErrors(const std::string& body) {
    json j = json::parse(body, nullptr, false);
    if (j.is_discarded() || !j.contains("errors")) {
        std::fprintf(stderr, "%s\n", body.c_str());
        return;
    }
    for (auto& e : j["errors"]) {
        std::string loc;
        if (!e.value("file", std::string()).empty())
            loc = e.value("file", std::string()) + ":" + std::to_string(e.value("line", 0)) + ":" +
                  std::to_string(e.value("column", 0)) + ": ";
        std::string path = e.value("path", std::string());
        std::fprintf(stderr, "%s%s%s\n", loc.c_str(), path.empty() ? "" : (path + ": ").c_str(),
                     e.value("message", std::string()).c_str());
    }
}

std::string randomKey() {
    std::random_device rd;
    char buf[40];
    std::snprintf(buf, sizeof buf, "submit-%08x%08x%08x", rd(), rd(), rd());
    return buf;
}

// Relative mesh files (as the scene writes them) that must travel with a scene.
void addMeshFiles(const SceneDesc& scene, const std::string& prefix, std::set<std::string>& out) {
    for (auto& o : scene.objects)
        if (o.type == ObjectType::Mesh && !o.file.empty() && !fs::path(o.file).is_absolute())
            out.insert((fs::path(prefix) / o.file).lexically_normal().string());
}

void progressBar(const std::string& label, double fraction, const std::string& phase) {
    const int width = 30;
    int filled = int(fraction * width + 0.5);
    std::string bar(size_t(std::max(0, std::min(width, filled))), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%% %-12s", label.c_str(), bar.c_str(),
                 int(fraction * 100 + 0.5), phase.c_str());
    std::fflush(stderr);
}

class Api {
public:
    Api(const std::string& url, const std::string& token) : m_client(url) {
        m_client.set_connection_timeout(5, 0);
        m_client.set_read_timeout(120, 0);
        m_client.set_write_timeout(120, 0);
        if (!token.empty()) m_client.set_bearer_token_auth(token);
    }
    httplib::Result get(const std::string& path) {
        httplib::Result r = m_client.Get(path);
        for (int i = 0; i < 3 && !r; ++i) { // a busy or restarting server: retry briefly
            std::this_thread::sleep_for(std::chrono::milliseconds(500 * (i + 1)));
            r = m_client.Get(path);
        }
        return r;
    }
    httplib::Client& client() { return m_client; }

private:
    httplib::Client m_client;
};

bool download(Api& api, const std::string& path, const fs::path& out) {
    auto r = api.get(path);
    if (!r || r->status != 200) {
        std::fprintf(stderr, "gpm submit: cannot download %s (%s)\n", path.c_str(),
                     r ? std::to_string(r->status).c_str() : httplib::to_string(r.error()).c_str());
        return false;
    }
    fs::create_directories(out.parent_path());
    std::ofstream f(out, std::ios::binary);
    f.write(r->body.data(), std::streamsize(r->body.size()));
    return bool(f);
}

bool downloadJob(Api& api, const std::string& id, const std::string& rawName, const fs::path& dir) {
    // The server's names are not trusted to stay inside -o DIR.
    const std::string name = safeFileName(rawName, "job");
    std::string base = "/v1/jobs/" + id;
    bool ok = download(api, base + "/image.exr", dir / (name + ".exr"));
    ok &= download(api, base + "/preview.png", dir / (name + ".png"));
    ok &= download(api, base + "/stats?format=json", dir / (name + ".stats.json"));
    // Every statistic, as a local render's NAME.stats.md has them.
    ok &= download(api, base + "/stats?format=md&form=long", dir / (name + ".stats.md"));
    return ok;
}

int submit(const SubmitArgs& a) {
    std::string text;
    if (!readFile(a.file, text)) {
        std::fprintf(stderr, "gpm submit: cannot read %s\n", a.file.c_str());
        return 2;
    }
    const fs::path dir = fs::path(a.file).parent_path();
    const bool catalog = isCatalogFile(a.file);
    // Validate locally first: the same parser the server runs, so errors show at once.
    std::set<std::string> files;
    if (catalog) {
        CatalogParseResult r = parseCatalogFile(a.file);
        if (r.hasErrors()) {
            for (auto& e : r.errors)
                if (!e.warning) std::fprintf(stderr, "%s\n", e.format().c_str());
            return 2;
        }
        const std::string& base = r.base;
        if (!base.empty()) files.insert(fs::path(base).lexically_normal().string());
        for (auto& item : r.items)
            addMeshFiles(item.scene, fs::path(base).parent_path().string(), files);
    } else {
        SceneParseResult r = parseSceneFile(a.file);
        if (!r.ok()) {
            for (auto& e : r.errors)
                if (!e.warning) std::fprintf(stderr, "%s\n", e.format().c_str());
            return 2;
        }
        addMeshFiles(*r.scene, "", files);
    }

    httplib::MultipartFormDataItems items;
    items.push_back({"scene", text, fs::path(a.file).filename().string(), "application/yaml"});
    if (!a.name.empty()) items.push_back({"name", a.name, "", ""});
    items.push_back({"priority", std::to_string(a.priority), "", ""});
    for (auto& f : files) {
        std::string content;
        if (!readFile((dir / f).string(), content)) {
            std::fprintf(stderr, "gpm submit: cannot read %s\n", (dir / f).string().c_str());
            return 2;
        }
        items.push_back({"file", content, f, "application/octet-stream"});
    }

    Api api(a.server, a.token);
    const std::string route = catalog ? "/v1/catalogs" : "/v1/jobs";
    // One key for every retry: a submission that reached the server is not duplicated.
    httplib::Headers headers = {{"Idempotency-Key", randomKey()}};
    httplib::Result res = api.client().Post(route, headers, items);
    for (int i = 0; i < 3 && (!res || res->status == 503); ++i) {
        std::this_thread::sleep_for(std::chrono::seconds(1 << i));
        res = api.client().Post(route, headers, items);
    }
    if (!res) {
        std::fprintf(stderr, "gpm submit: cannot reach %s: %s\n", a.server.c_str(),
                     httplib::to_string(res.error()).c_str());
        return 1;
    }
    if (res->status != 202) {
        std::fprintf(stderr, "gpm submit: the server refused %s (HTTP %d):\n", a.file.c_str(),
                     res->status);
        printServerErrors(res->body);
        return res->status >= 400 && res->status < 500 && res->status != 401 ? 2 : 1;
    }
    json j = json::parse(res->body, nullptr, false);
    const std::string id = j.value("id", std::string());
    const std::string name = j.value("name", std::string("job"));
    std::printf("%s %s submitted: %s\n", catalog ? "catalog" : "job", id.c_str(),
                (a.server + route + "/" + id).c_str());
    std::fflush(stdout);
    if (!a.wait && a.outDir.empty()) return 0;

    const bool bar = !a.quiet && isatty(STDERR_FILENO);
    auto t0 = std::chrono::steady_clock::now();
    json last;
    for (;;) {
        auto r = api.get(route + "/" + id);
        if (!r || r->status != 200) {
            std::fprintf(stderr, "\ngpm submit: lost the job (%s)\n",
                         r ? std::to_string(r->status).c_str()
                           : httplib::to_string(r.error()).c_str());
            return 1;
        }
        last = json::parse(r->body, nullptr, false);
        bool done;
        double fraction;
        std::string phase;
        if (catalog) {
            double sum = 0;
            for (auto& it : last["items"])
                sum += it["state"] == "succeeded" ? 1.0 : it["progress"].value("fraction", 0.0);
            size_t n = std::max<size_t>(1, last["items"].size());
            fraction = sum / double(n);
            phase = std::to_string(last.value("items_done", 0)) + "/" + std::to_string(n);
            done = last.value("state", std::string()) == "done";
        } else {
            std::string state = last.value("state", std::string());
            fraction = last["progress"].value("fraction", 0.0);
            phase = state == "running" ? last["progress"].value("phase", std::string()) : state;
            done = state == "succeeded" || state == "failed" || state == "canceled";
        }
        if (bar) progressBar(name, fraction, phase);
        if (done) break;
        double waited =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (a.timeout > 0 && waited > a.timeout) {
            std::fprintf(stderr, "\ngpm submit: gave up waiting after %.0f s\n", waited);
            return 1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    if (bar) std::fprintf(stderr, "\n");

    int status = 0;
    if (catalog) {
        for (auto& it : last["items"]) {
            std::string st = it.value("state", std::string());
            std::printf("  %-40s %s%s\n", it.value("name", std::string()).c_str(), st.c_str(),
                        it["error"].is_string() ? (": " + it["error"].get<std::string>()).c_str()
                                                : "");
            if (st != "succeeded") status = 1;
        }
    } else {
        std::string st = last.value("state", std::string());
        std::printf("job %s %s%s\n", id.c_str(), st.c_str(),
                    last["error"].is_string() ? (": " + last["error"].get<std::string>()).c_str()
                                              : "");
        if (st != "succeeded") status = 1;
    }
    if (!a.outDir.empty()) {
        fs::path out(a.outDir);
        fs::create_directories(out);
        if (catalog) {
            for (auto& it : last["items"])
                if (it.value("state", std::string()) == "succeeded")
                    if (!downloadJob(api, it["id"], it["name"], out)) status = 1;
            std::string cname = safeFileName(last.value("name", std::string("catalog")), "catalog");
            if (!download(api, route + "/" + id + "/contact.png", out / (cname + ".contact.png")))
                status = 1;
            // The stats table, named as `gpm catalog` names its own.
            for (const char* ext : {"md", "csv"})
                if (!download(api, route + "/" + id + "?format=" + ext,
                              out / (cname + ".table." + ext)))
                    status = 1;
            if (!download(api, route + "/" + id, out / (cname + ".catalog.json"))) status = 1;
        } else if (status == 0) {
            if (!downloadJob(api, id, name, out)) status = 1;
        }
        if (status == 0) std::printf("outputs in %s\n", out.string().c_str());
    }
    return status;
}

} // namespace

void addSubmitCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<SubmitArgs>();
    auto* cmd = app.add_subcommand("submit", "Send a scene or catalog to a gpm job server");
    cmd->add_option("file", args->file, "Scene or catalog file")->required();
    cmd->add_option("--server", args->server, "Server URL")->capture_default_str();
    cmd->add_option("--token", args->token, "Bearer token (default $GPM_TOKEN)");
    cmd->add_flag("--wait", args->wait, "Wait for the job, with a progress bar");
    cmd->add_option("-o,--output", args->outDir,
                    "Download the EXR, PNG and stats here when done (implies --wait)");
    cmd->add_option("--name", args->name, "Job name (default the scene's name)");
    cmd->add_option("--priority", args->priority, "Higher runs first")->capture_default_str();
    cmd->add_option("--timeout", args->timeout, "Seconds to wait before giving up (0 = forever)");
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar");
    cmd->callback([args, &exitCode] {
        if (args->token.empty())
            if (const char* env = std::getenv("GPM_TOKEN")) args->token = env;
        exitCode = submit(*args);
    });
}

} // namespace gpm::cli
