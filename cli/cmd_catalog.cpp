// `gpm catalog CATALOG -o DIR [--server URL] [--threads N] [--spp N] [--scale F] [--allow-paths
// DIR] [--force] [--form summary|long]`: validates every item, renders each (resumable: complete
// items are skipped), then writes a captioned contact sheet and the catalog's stats table
// (CATALOG.table.md, .csv, .json).
#include "cli/commands.h"
#include "cli/signals.h"
#include "core/files.h"
#include "engine/output/output.h"
#include "experiments/batch.h"
#include "experiments/catalog_contact_sheet.h"
#include "experiments/run_check.h"
#include "experiments/stats_table.h"
#include "sceneformat/parser.h"

#include <atomic>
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

struct CatalogArgs {
    std::string catalog;
    std::string outDir = ".";
    std::string server;
    std::optional<uint32_t> threads, spp;
    double scale = 1.0;
    bool force = false;
    std::vector<std::string> allowPaths;
    std::string form = "summary";
};

// --server: the catalog goes through `gpm submit` (the existing API client), which downloads every
// item's outputs into the folder; the scene hash is then added to each stats file so a later run
// (local or remote) sees them as complete.
int submitToServer(const CatalogArgs& a, const std::vector<CatalogItem>& items) {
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
    for (const CatalogItem& item : items) {
        fs::path js = fs::path(a.outDir) / (item.name + ".stats.json");
        std::ifstream in(js);
        if (!in) continue;
        try {
            nlohmann::json j = nlohmann::json::parse(in);
            j["stats"][kSceneHashSection][kSceneHashKey] = sceneHash(item.scene);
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
    std::string catalogName = safeFileName(r.name.empty() ? stem : r.name, stem);
    std::vector<CatalogItem>& items = r.items;
    // Item names are file-safe and unique (sceneformat/parser.h): each item's files are NAME.*.
    std::vector<StatsItem> rows;
    for (CatalogItem& item : items) {
        SceneDesc& s = item.scene;
        if (a.threads) s.render.threads = *a.threads;
        if (a.spp) s.render.spp = *a.spp;
        applyScale(s, a.scale);
        rows.push_back({item.name, "canceled", item.matrix, std::nullopt});
    }
    int status = 0;
    if (!a.server.empty()) {
        bool all = !a.force;
        for (size_t i = 0; i < items.size() && all; ++i)
            all = outputsComplete(a.outDir, items[i].name, sceneHash(items[i].scene),
                                  int(items[i].scene.render.width),
                                  int(items[i].scene.render.height));
        if (!all && (a.threads || a.spp || a.scale != 1.0))
            std::fprintf(stderr, "warning: --threads/--spp/--scale apply to local renders; the "
                                 "server renders the catalog as written\n");
        if (!all) status = submitToServer(a, items);
        for (size_t i = 0; i < items.size(); ++i) {
            RenderStats st;
            // Server renders use the file's settings: check against those when overrides differ.
            if (outputsComplete(a.outDir, items[i].name, sceneHash(items[i].scene),
                                int(items[i].scene.render.width), int(items[i].scene.render.height),
                                nullptr, &st))
                rows[i].stats = st;
            else
                rows[i].stats =
                    readStatsFile((fs::path(a.outDir) / (items[i].name + ".stats.json")).string());
            rows[i].state = rows[i].stats ? "succeeded" : "failed";
        }
    } else {
        InterruptFlag interrupt;
        for (size_t i = 0; i < items.size(); ++i) {
            const SceneDesc& s = items[i].scene;
            std::string tag = "[" + std::to_string(i + 1) + "/" + std::to_string(items.size()) +
                              "] " + items[i].name;
            std::fprintf(stderr, "%s: %s %ux%u %u spp\n", tag.c_str(),
                         toString(s.render.integrator), s.render.width, s.render.height,
                         s.render.spp);
            BatchItem bi{s, a.outDir, items[i].name, !a.force, interrupt.flag()};
            BatchResult br = renderBatchItem(bi, [&tag](const std::string& line) {
                std::fprintf(stderr, "%s: %s\n", tag.c_str(), line.c_str());
            });
            if (br.ok) {
                std::fprintf(stderr, "%s: %s (%.1f s)\n", tag.c_str(),
                             br.skipped ? "complete, skipped" : "done", br.wallSeconds);
                rows[i].stats = br.stats;
                rows[i].state = "succeeded";
            } else {
                std::fprintf(stderr, "%s: failed: %s\n", tag.c_str(), br.error.c_str());
                status = 1;
                rows[i].state = br.error == "canceled" ? "canceled" : "failed";
                if (br.error == "canceled") {
                    status = 130;
                    break;
                }
            }
        }
    }
    std::vector<std::string> previews, captions;
    for (const CatalogItem& item : items) {
        previews.push_back((fs::path(a.outDir) / (item.name + ".png")).string());
        captions.push_back(catalogItemCaption(item.name, item.matrix));
    }
    std::string sheet = (fs::path(a.outDir) / (catalogName + ".contact.png")).string();
    try {
        writeCatalogContactSheet(previews, captions, sheet);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpm: error: contact sheet: %s\n", e.what());
        status = status ? status : 1;
    }
    StatsTable t = statsTable(rows, *parseStatsForm(a.form));
    // ".table", not ".stats": an item may carry the catalog's name (a catalog without a matrix).
    const std::string base = (fs::path(a.outDir) / (catalogName + ".table")).string();
    writeTextFile(base + ".md", "# " + catalogName + "\n\n" + t.toMarkdown());
    writeTextFile(base + ".csv", t.toCsv());
    writeTextFile(base + ".json", t.toJson().dump(1) + "\n");
    std::printf("%s\nwrote %s, %s.md, %s.csv, %s.json\n", t.toMarkdown().c_str(), sheet.c_str(),
                base.c_str(), base.c_str(), base.c_str());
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
    cmd->add_option("--form", args->form,
                    "stats table: summary (a row per item) or long (a row per statistic)")
        ->check(CLI::IsMember({"summary", "long"}));
    cmd->add_option("--allow-paths", args->allowPaths,
                    "folder that scene files may reference outside their own (repeatable)")
        ->allow_extra_args(false);
    cmd->callback([args, &exitCode] { exitCode = runCatalog(*args); });
}

} // namespace gpm::cli
