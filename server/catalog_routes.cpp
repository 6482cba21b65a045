// The catalog routes: submit (one job per item), read (items and the stats table) and the
// contact sheet, with the captions and table of `gpm catalog` (experiments/).
#include "experiments/catalog_contact_sheet.h"
#include "jobs/artifacts.h"
#include "server/server_impl.h"

#include <spdlog/spdlog.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace gpm::server {

using jobs::Job;
using jobs::JobState;

namespace {
// Beside a catalog: its items' captions and matrix values by item name, written at submission.
constexpr const char* kCaptionsFile = "captions.json";
constexpr const char* kMatrixFile = "matrix.json";
} // namespace

std::optional<jobs::Catalog> ApiServer::Impl::catalogFromPath(const httplib::Request& req,
                                                              httplib::Response& res) {
    std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : "";
    auto cat = jobs::isValidId(id) ? store->getCatalog(id) : std::nullopt;
    if (!cat) sendError(res, 404, "no catalog with id \"" + id + "\"", "id");
    return cat;
}

void ApiServer::Impl::submitCatalog(const httplib::Request& req, httplib::Response& res) {
    Submission up;
    if (!readSubmission(req, res, up)) return;
    if (!backend.parseCatalog || !backend.printScene)
        return sendError(res, 501, "catalogs are not available on this server");

    stage(up);
    CatalogParseResult parsed = backend.parseCatalog(up.text, "catalog.yaml", up.input.string());
    if (parsed.hasErrors() || parsed.items.empty())
        return sendInvalid(res, parsed.errors, "the catalog has no items");
    json errs = json::array();
    for (size_t i = 0; i < parsed.items.size(); ++i)
        for (auto& v : checkLimits(parsed.items[i].scene, options.limits))
            errs.push_back(errorItem(parsed.items[i].name + ": " + v.message,
                                     "items[" + std::to_string(i) + "]." + v.path, "catalog.yaml"));
    if (!errs.empty()) return sendJson(res, 422, {{"errors", errs}});
    auto counts = store->countByState();
    if (uint64_t(counts[JobState::Queued]) + parsed.items.size() > options.limits.maxQueued) {
        res.set_header("Retry-After", "30");
        return sendError(res, 503,
                         "the catalog's " + std::to_string(parsed.items.size()) +
                             " items do not fit in the queue; retry later");
    }

    jobs::Catalog cat;
    cat.id = jobs::newId("c");
    cat.name = up.name.empty() ? parsed.name : up.name;
    cat.idempotencyKey = up.key;
    cat.sceneText = up.text;
    std::vector<Job> items;
    // The contact sheet's captions and the stats table's matrix columns, as `gpm catalog` has them.
    json captions = json::object(), matrix = json::object();
    // Items print mesh paths as the base scene writes them: relative to the base's folder.
    std::string baseFolder = "catalogs/" + cat.id + "/" + jobs::kInputDir;
    std::string sub = fs::path(jobs::safeRelativePath(parsed.base)).parent_path().string();
    if (!sub.empty()) baseFolder += "/" + sub;
    for (auto& item : parsed.items) {
        Job j;
        j.baseDir = baseFolder;
        j.name = item.name;
        captions[item.name] = catalogItemCaption(item.name, item.matrix);
        matrix[item.name] = item.matrix;
        j.priority = up.priority;
        j.sceneText = backend.printScene(item.scene);
        for (auto& f : up.files) j.files.push_back(f.first);
        j.timeLimit = up.timeLimit;
        items.push_back(std::move(j));
    }
    fs::path dir = store->catalogDir(cat.id);
    keepInputs(up, dir, "catalog.yaml", "catalogs/" + cat.id);
    putCatalogFile(cat.id, kCaptionsFile, captions.dump());
    putCatalogFile(cat.id, kMatrixFile, matrix.dump());
    auto [stored, created] = store->insertCatalog(cat, items);
    if (!created) {
        std::error_code ec;
        fs::remove_all(dir, ec);
        res.set_header("Idempotent-Replayed", "true");
    } else {
        spdlog::info("catalog {}: submitted with {} item(s)", stored.id, items.size());
        queue->wake();
    }
    json ids = json::array();
    for (auto& j : store->catalogItems(stored.id))
        ids.push_back({{"id", j.id}, {"name", j.name}, {"state", jobs::toString(j.state)}});
    res.set_header("Location", "/v1/catalogs/" + stored.id);
    sendJson(res, 202,
             {{"id", stored.id},
              {"name", stored.name},
              {"state", "queued"},
              {"items", ids},
              {"links",
               {{"self", "/v1/catalogs/" + stored.id},
                {"contact_sheet", "/v1/catalogs/" + stored.id + "/contact.png"}}}});
}

void ApiServer::Impl::getCatalog(const httplib::Request& req, httplib::Response& res) {
    auto cat = catalogFromPath(req, res);
    if (!cat) return;
    std::string fmt = wantedFormat(req);
    if (fmt != "json" && fmt != "md" && fmt != "csv")
        return sendError(res, 400, "unknown format \"" + fmt + "\" (json, md, csv)", "format");
    auto form = wantedForm(req, res);
    if (!form) return;
    auto items = store->catalogItems(cat->id);
    std::string text;
    json matrix = readCatalogFile(cat->id, kMatrixFile, text) ? json::parse(text, nullptr, false)
                                                              : json(); // older catalogs: none
    std::vector<StatsItem> rows;
    json itemsJson = json::array();
    size_t done = 0;
    for (auto& j : items) {
        if (jobs::isFinal(j.state)) ++done;
        itemsJson.push_back(jobs::toJson(j));
        StatsItem row{j.name, jobs::toString(j.state), {}, std::nullopt};
        if (matrix.is_object() && matrix.contains(j.name)) {
            try {
                row.matrix = matrix[j.name].get<decltype(row.matrix)>();
            } catch (const json::exception&) {
            }
        }
        json stats;
        if (j.state == JobState::Succeeded && readArtifact(j.id, jobs::kStatsJsonFile, text))
            stats = json::parse(text, nullptr, false);
        if (stats.is_object()) row.stats = RenderStats::fromJson(stats);
        rows.push_back(std::move(row));
    }
    StatsTable table = statsTable(rows, *form);
    if (fmt == "md") return res.set_content(table.toMarkdown(), "text/markdown; charset=utf-8");
    if (fmt == "csv") return res.set_content(table.toCsv(), "text/csv; charset=utf-8");
    std::string state = done == items.size() ? "done" : "running";
    json body = {{"id", cat->id},
                 {"name", cat->name},
                 {"created_at", jobs::formatTime(cat->createdAt)},
                 {"state", state},
                 {"items_done", done},
                 {"items_total", items.size()},
                 {"items", itemsJson},
                 {"stats", table.toJson()},
                 {"links", {{"self", "/v1/catalogs/" + cat->id}}}};
    if (state == "done")
        body["links"]["contact_sheet"] = "/v1/catalogs/" + cat->id + "/contact.png";
    sendJson(res, 200, body);
}

void ApiServer::Impl::getContactSheet(const httplib::Request& req, httplib::Response& res) {
    auto cat = catalogFromPath(req, res);
    if (!cat) return;
    auto items = store->catalogItems(cat->id);
    size_t done = 0;
    for (auto& j : items) done += jobs::isFinal(j.state) ? 1 : 0;
    if (done < items.size())
        return sendError(res, 409,
                         "catalog " + cat->id + " is not finished (" + std::to_string(done) +
                             " of " + std::to_string(items.size()) + " items done)");
    fs::path sheet = fs::path(store->catalogDir(cat->id)) / "contact.png";
    static std::mutex sheetMutex; // one composition at a time; later requests reuse the file
    std::lock_guard lk(sheetMutex);
    if (!fs::exists(sheet)) {
        std::string text;
        readCatalogFile(cat->id, kCaptionsFile, text);
        json captions = json::parse(text, nullptr, false); // none (older catalogs): names only
        std::vector<std::string> previews, lines;
        for (auto& j : items) {
            fs::path preview = fs::path(store->jobDir(j.id)) / jobs::kPreviewFile;
            std::string data;
            // A shared store: the previews come from it into this host's folder first.
            if (!store->filesAreLocal() && !fs::exists(preview) &&
                readArtifact(j.id, jobs::kPreviewFile, data))
                jobs::writeFileAtomic(preview.string(), data);
            previews.push_back(preview.string());
            auto it = captions.is_object() ? captions.find(j.name) : captions.end();
            lines.push_back(it != captions.end() && it->is_string() ? it->get<std::string>()
                                                                    : j.name);
        }
        try {
            writeCatalogContactSheet(previews, lines, sheet.string());
        } catch (const std::exception& e) {
            return sendError(res, 500, std::string("contact sheet failed: ") + e.what());
        }
    }
    if (!sendFile(res, sheet.string(), "image/png"))
        sendError(res, 500, "cannot read the contact sheet");
}

} // namespace gpm::server
