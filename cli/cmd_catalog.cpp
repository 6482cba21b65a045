// `gpm catalog CATALOG -o DIR [--server URL] [--threads N] [--spp N] [--scale F] [--allow-paths
// DIR] [--force]`: validates every item, renders each (resumable: complete items are skipped),
// then writes a captioned contact sheet and one stats table (Markdown + CSV) for the catalog.
#include "cli/commands.h"
#include "experiments/batch.h"
#include "experiments/contact_sheet.h"
#include "experiments/run_check.h"
#include "experiments/table.h"
#include "engine/output/output.h"
#include "sceneformat/parser.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace gpm::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_catalogCancel{false};
extern "C" void onCatalogSigint(int) {
    g_catalogCancel.store(true);
}

struct CatalogArgs {
    std::string catalog;
    std::string outDir = ".";
    std::string server;
    std::optional<uint32_t> threads, spp;
    double scale = 1.0;
    bool force = false;
    std::vector<std::string> allowPaths;
};

std::string overridesText(const CatalogItem& item) {
    std::string s;
    for (auto& [k, v] : item.overrides) s += (s.empty() ? "" : "; ") + k + "=" + v;
    return s;
}

std::string num(const RenderStats& st, const char* section, const char* key, int digits = 4) {
    const RenderStats::Entry* e = st.find(section, key);
    if (!e) return "-";
    if (auto d = std::get_if<double>(&e->value)) return fmtNumber(*d, digits);
    if (auto i = std::get_if<int64_t>(&e->value)) return std::to_string(*i);
    if (auto s = std::get_if<std::string>(&e->value)) return *s;
    return "-";
}

ResultTable statsTable(const std::vector<CatalogItem>& items, const std::vector<std::string>& names,
                       const std::vector<std::optional<RenderStats>>& stats) {
    ResultTable t;
    t.headers = {"name",          "integrator",     "overrides", "photon pass s", "cluster s",
                 "merge s",       "render s",       "total s",   "rays",          "groups",
                 "valid share %", "peak memory MB", "status"};
    for (size_t i = 0; i < items.size(); ++i) {
        const SceneDesc& s = items[i].scene;
        std::vector<std::string> row = {names[i], toString(s.render.integrator),
                                        overridesText(items[i])};
        if (!stats[i]) {
            row.resize(t.headers.size(), "-");
            row.back() = "failed";
            t.rows.push_back(row);
            continue;
        }
        const RenderStats& st = *stats[i];
        for (const char* k : {"photon_pass_s", "cluster_s", "merge_s", "render_s", "total_s"})
            row.push_back(num(st, "phases", k));
        row.push_back(num(st, "counts", "rays"));
        row.push_back(num(st, "grouping", "caustic_groups"));
        row.push_back(num(st, "grouping", "caustic_valid_photon_share"));
        double peak = st.number("memory", "peak_rss", -1);
        row.push_back(peak >= 0 ? fmtNumber(peak / 1e6, 4) : "-");
        row.push_back("ok");
        t.rows.push_back(row);
    }
    return t;
}

// --server: the catalog goes through `gpm submit` (the existing API client), which downloads every
// item's outputs into the folder; the scene hash is then added to each stats file so a later run
// (local or remote) sees them as complete.
int submitToServer(const CatalogArgs& a, const std::vector<CatalogItem>& items,
                   const std::vector<std::string>& names) {
    std::error_code exeError;
    // The running binary (the shell that std::system starts would see its own /proc/self/exe).
    std::string self = fs::read_symlink("/proc/self/exe", exeError).string();
    if (exeError || self.empty()) self = "gpm";
    std::vector<std::string> argv = {self,     "submit", a.catalog, "--server",
                                     a.server, "-o",     a.outDir};
    std::string cmd;
    for (auto& s : argv) {
        std::string q = "'";
        for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
        cmd += q + "' ";
    }
    std::fprintf(stderr, "catalog: submitting %zu items to %s\n", items.size(), a.server.c_str());
    int rc = std::system(cmd.c_str());
    if (rc != 0) {
        std::fprintf(stderr, "gpm: error: submit to %s failed (status %d)\n", a.server.c_str(), rc);
        return 1;
    }
    for (size_t i = 0; i < items.size(); ++i) {
        // `gpm submit` names files by the raw item name; local renders use the safe name.
        if (items[i].name != names[i])
            for (const char* ext : {".exr", ".png", ".stats.json", ".stats.md"}) {
                fs::path from = fs::path(a.outDir) / (items[i].name + ext);
                std::error_code renameError;
                if (fs::exists(from, renameError))
                    fs::rename(from, fs::path(a.outDir) / (names[i] + ext), renameError);
            }
        fs::path js = fs::path(a.outDir) / (names[i] + ".stats.json");
        std::ifstream in(js);
        if (!in) continue;
        try {
            nlohmann::json j = nlohmann::json::parse(in);
            j["stats"][kSceneHashSection][kSceneHashKey] = sceneHash(items[i].scene);
            writeTextFile(js.string(), j.dump(1));
        } catch (const std::exception&) {
        }
    }
    return 0;
}

int runCatalog(const CatalogArgs& a) {
    ParseOptions opt;
    opt.allowedPaths = a.allowPaths;
    CatalogParseResult r = parseCatalogFile(a.catalog, opt);
    for (const SceneError& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    if (r.hasErrors()) {
        std::fprintf(stderr, "gpm: %s: invalid catalog, nothing rendered\n", a.catalog.c_str());
        return 2;
    }
    std::error_code ec;
    fs::create_directories(a.outDir, ec);
    if (ec) {
        std::fprintf(stderr, "gpm: error: cannot create %s: %s\n", a.outDir.c_str(),
                     ec.message().c_str());
        return 1;
    }
    std::string stem = fs::path(a.catalog).stem().string();
    std::string catalogName = safeItemName(r.name.empty() ? stem : r.name, stem);
    std::vector<CatalogItem>& items = r.items;
    std::vector<std::string> names;
    for (size_t i = 0; i < items.size(); ++i) {
        SceneDesc& s = items[i].scene;
        if (a.threads) s.render.threads = *a.threads;
        if (a.spp) s.render.spp = *a.spp;
        applyScale(s, a.scale);
        names.push_back(safeItemName(items[i].name, catalogName + "_" + std::to_string(i)));
    }
    std::vector<std::optional<RenderStats>> stats(items.size());
    int status = 0;
    if (!a.server.empty()) {
        bool all = !a.force;
        for (size_t i = 0; i < items.size() && all; ++i)
            all = outputsComplete(a.outDir, names[i], sceneHash(items[i].scene),
                                  int(items[i].scene.render.width),
                                  int(items[i].scene.render.height));
        if (!all && (a.threads || a.spp || a.scale != 1.0))
            std::fprintf(stderr, "warning: --threads/--spp/--scale apply to local renders; the "
                                 "server renders the catalog as written\n");
        if (!all) status = submitToServer(a, items, names);
        for (size_t i = 0; i < items.size(); ++i) {
            RenderStats st;
            // Server renders use the file's settings: check against those when overrides differ.
            if (outputsComplete(a.outDir, names[i], sceneHash(items[i].scene),
                                int(items[i].scene.render.width), int(items[i].scene.render.height),
                                nullptr, &st))
                stats[i] = st;
            else if (auto s =
                         readStatsFile((fs::path(a.outDir) / (names[i] + ".stats.json")).string()))
                stats[i] = *s;
        }
    } else {
        g_catalogCancel = false;
        auto previous = std::signal(SIGINT, onCatalogSigint);
        for (size_t i = 0; i < items.size(); ++i) {
            const SceneDesc& s = items[i].scene;
            std::string tag =
                "[" + std::to_string(i + 1) + "/" + std::to_string(items.size()) + "] " + names[i];
            std::fprintf(stderr, "%s: %s %ux%u %u spp\n", tag.c_str(),
                         toString(s.render.integrator), s.render.width, s.render.height,
                         s.render.spp);
            BatchItem bi{s, a.outDir, names[i], !a.force, &g_catalogCancel};
            BatchResult br = renderBatchItem(bi, [&tag](const std::string& line) {
                std::fprintf(stderr, "%s: %s\n", tag.c_str(), line.c_str());
            });
            if (br.ok) {
                std::fprintf(stderr, "%s: %s (%.1f s)\n", tag.c_str(),
                             br.skipped ? "complete, skipped" : "done", br.wallSeconds);
                stats[i] = br.stats;
            } else {
                std::fprintf(stderr, "%s: failed: %s\n", tag.c_str(), br.error.c_str());
                status = 1;
                if (br.error == "canceled") {
                    status = 130;
                    break;
                }
            }
        }
        std::signal(SIGINT, previous);
    }
    std::vector<std::string> previews, labels;
    for (size_t i = 0; i < items.size(); ++i) {
        previews.push_back((fs::path(a.outDir) / (names[i] + ".png")).string());
        std::string label = overridesText(items[i]);
        labels.push_back(label.empty() ? names[i] : label);
    }
    std::string sheet = (fs::path(a.outDir) / (catalogName + ".contact.png")).string();
    try {
        writeCaptionedContactSheet(previews, labels, sheet, 256);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpm: error: contact sheet: %s\n", e.what());
        status = status ? status : 1;
    }
    ResultTable t = statsTable(items, names, stats);
    fs::path base = fs::path(a.outDir) / catalogName;
    writeTextFile(base.string() + ".stats.md", "# " + catalogName + "\n\n" + t.toMarkdown());
    writeTextFile(base.string() + ".stats.csv", t.toCsv());
    std::printf("%s\nwrote %s, %s.stats.md, %s.stats.csv\n", t.toMarkdown().c_str(), sheet.c_str(),
                base.c_str(), base.c_str());
    return status;
}

} // namespace

void addCatalogCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<CatalogArgs>();
    CLI::App* cmd = app.add_subcommand(
        "catalog", "Render every item of a catalog (resumable) with a contact sheet and a stats "
                   "table");
    cmd->add_option("catalog", args->catalog, "catalog file")->required();
    cmd->add_option("-o,--output", args->outDir, "output folder (created if missing)");
    cmd->add_option("--server", args->server, "render through a gpm server (http://host:port)");
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_option("--spp", args->spp, "samples per pixel (overrides every item's render.spp)");
    cmd->add_option("--scale", args->scale,
                    "resolution × F and photon counts × F² for quick runs (default 1)")
        ->check(CLI::Range(0.01, 4.0));
    cmd->add_flag("--force", args->force, "render every item again, even when complete");
    cmd->add_option("--allow-paths", args->allowPaths,
                    "folder that scene files may reference outside their own (repeatable)")
        ->allow_extra_args(false);
    cmd->callback([args, &exitCode] { exitCode = runCatalog(*args); });
}

} // namespace gpm::cli
