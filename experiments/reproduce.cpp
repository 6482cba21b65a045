// Rendering an experiment suite's runs and writing its page.
#include "experiments/reproduce.h"

#include "core/image_file.h"
#include "engine/output/output.h"
#include "experiments/dissertation.h"
#include "experiments/plot.h"
#include "experiments/table.h"
#include "experiments/uv_sphere.h"
#include "sceneformat/parser.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>

namespace gpm {
namespace {

namespace fs = std::filesystem;

std::string machine() {
    std::ifstream in("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores";
}

// A small PNG of the run's preview (at most `maxWidth` wide) for the results page.
void writeThumb(const std::string& preview, const std::string& out, int maxWidth) {
    const ImageFile src = readImageFile(preview);
    int w = std::min(maxWidth, src.width),
        h = std::max(1, int(std::lround(double(src.height) * w / src.width)));
    const ImageFile rgb = rgbChannels(src);
    const ImageFile small = w == src.width ? rgb : resizeImage(rgb, w, h);
    writeRgb8File(out, small.width, small.height, small.pixels.data());
}

void say(const ReproduceOptions& o, const std::string& line) {
    if (o.log) o.log(line);
}

// Parses each scene once, then renders the runs (all, or those in `only`).
bool renderRuns(const ExperimentSuite& suite, const ReproduceOptions& o, ReproduceResult& res) {
    fs::path scenes(o.scenes);
    ParseOptions opt;
    opt.allowedPaths = {(scenes / "..").lexically_normal().string()};
    std::map<std::string, SceneDesc> parsed;
    for (const RunSpec& r : suite.runs) {
        if (parsed.count(r.scene)) continue;
        SceneParseResult p = parseSceneFile((scenes / r.scene).string(), opt);
        for (auto& e : p.errors) say(o, e.format());
        if (!p.ok()) {
            res.status = 2;
            res.error = "cannot read " + (scenes / r.scene).string();
            return false;
        }
        parsed[r.scene] = *p.scene;
    }
    size_t index = 0;
    for (const RunSpec& r : suite.runs) {
        ++index;
        RunOutput& out = res.runs[r.id];
        out.spec = &r;
        out.desc = parsed[r.scene];
        r.overrides.apply(out.desc, o.ptSpp);
        applyScale(out.desc, o.scale);
        if (o.threads) out.desc.render.threads = *o.threads;
        if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), r.id) == o.only.end())
            continue;
        std::string tag =
            "[" + std::to_string(index) + "/" + std::to_string(suite.runs.size()) + "] " + r.id;
        const RenderSettings& rs = out.desc.render;
        say(o, tag + ": " + toString(rs.integrator) + " " + std::to_string(rs.width) + "x" +
                   std::to_string(rs.height) + " " + std::to_string(rs.spp) + " spp");
        out.result =
            renderBatchItem({out.desc, o.outDir, r.id, true, o.cancel}, [&](const std::string& l) {
                if (l.rfind("render", 0) != 0) say(o, tag + ": " + l);
            });
        if (!out.result.ok) {
            say(o, tag + ": failed: " + out.result.error);
            ++res.failures;
        } else {
            char secs[32];
            std::snprintf(secs, sizeof secs, "%.1f", out.result.wallSeconds);
            say(o, tag + ": " + (out.result.skipped ? "stored" : "done") + " (" + secs + " s)");
        }
    }
    return true;
}

struct PageWriter {
    const ReproduceOptions& o;
    ReproduceResult& res;
    fs::path imgDir;
    std::string rel = "results/";

    ReportFigure figure(const std::string& id) {
        ReportFigure f{id, "", "", ""};
        if (id.rfind("plot:", 0) == 0) {
            std::string stem = id.substr(5);
            f.id = stem;
            if (fs::exists(imgDir / (stem + ".png")))
                f.path = rel + stem + ".png", f.link = rel + stem + ".svg";
            else
                f.problem = "no data";
            return f;
        }
        if (!rendered(res.runs, id)) return f;
        try {
            writeThumb((fs::path(o.outDir) / (id + ".png")).string(),
                       (imgDir / (id + ".png")).string(), 256);
            f.path = rel + id + ".png";
        } catch (const std::exception& e) {
            f.problem = std::string("thumbnail failed: ") + e.what();
        }
        return f;
    }

    void plot(const PlotSpec& p) {
        std::vector<PlotSeries> series;
        for (auto& [key, legend] : p.series) {
            auto it = res.measurements.series.find(key);
            if (it == res.measurements.series.end()) continue;
            PlotSeries s = it->second;
            s.name = legend;
            series.push_back(s);
        }
        if (series.empty()) return;
        PlotOptions po;
        po.title = p.title, po.xLabel = p.xLabel, po.yLabel = p.yLabel;
        writePlotPng((imgDir / (p.file + ".png")).string(), series, po);
        writePlotSvg((imgDir / (p.file + ".svg")).string(), series, po);
    }

    void page(const PageSpec& spec, std::vector<ReportBlock>& out) {
        const Measurements& m = res.measurements;
        if (auto* t = std::get_if<TextSpec>(&spec)) {
            out.push_back(ReportParagraph{expandTemplate(t->text, m)});
        } else if (auto* l = std::get_if<ListSpec>(&spec)) {
            ReportList list;
            for (auto& i : l->items) list.items.push_back(expandTemplate(i, m));
            out.push_back(list);
        } else if (auto* ts = std::get_if<TableSpec>(&spec)) {
            ResultTable table;
            for (auto& h : ts->headers) table.headers.push_back(expandTemplate(h, m));
            for (auto& [run, args] : ts->rows) {
                if (ts->renderedOnly && !rendered(res.runs, run)) continue;
                std::vector<std::string> row;
                for (auto& c : ts->cells) row.push_back(expandTemplate(c, m, run, args));
                table.rows.push_back(row);
            }
            out.push_back(table);
        } else if (auto* fig = std::get_if<FigureSpec>(&spec)) {
            ReportFigureGrid grid;
            for (auto& h : fig->headers) grid.headers.push_back(expandTemplate(h, m));
            for (auto& row : fig->rows) {
                grid.rows.emplace_back();
                for (auto& id : row) grid.rows.back().push_back(figure(id));
            }
            out.push_back(grid);
        } else if (auto* p = std::get_if<PlotSpec>(&spec)) {
            plot(*p);
        } else if (auto* f = std::get_if<ExpectedFinding>(&spec)) {
            out.push_back(evaluate(*f, m));
        }
    }
};

std::string dateText() {
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    return date;
}

std::vector<ReportBlock> preamble(const ReproduceOptions& o, const ReproduceResult& res) {
    double renderSeconds = 0;
    for (auto& [id, r] : res.runs)
        if (r.result.ok) renderSeconds += r.result.stats.number("phases", "total_s");
    std::string scale = fmtNumber(o.scale, 6);
    std::vector<ReportBlock> out;
    out.push_back(ReportParagraph{
        "Written by `gpm reproduce -o " + o.outDir + " --scale " + scale + "` on " + dateText() +
        ", machine: " + machine() +
        ", commit: " + (o.commit.empty() ? std::string("not given (--commit)") : o.commit) +
        (o.generator.empty() || o.generator == o.commit
             ? std::string(".")
             : " (renders); page written from those stored renders by commit " + o.generator +
                   ".") +
        " The renders' total time is " + fmtNumber(renderSeconds, 4) +
        " s (sum of the runs' total s below; renders reused from the output folder keep the time "
        "they took when made)."});
    if (o.scale != 1.0)
        out.push_back(ReportParagraph{
            "**Reduced settings:** this run used `--scale " + scale + "`: every image at " + scale +
            "× the dissertation's resolution and photon counts × " +
            fmtNumber(o.scale * o.scale, 6) +
            " (photons per pixel kept), the same spp and depths, not the full settings "
            "(`--scale 1`, the default). Times below are for these reduced renders, so they are "
            "not comparable one to one with the dissertation's."});
    out.push_back(ReportParagraph{"PT renders use " + std::to_string(o.ptSpp) +
                                  " spp (the dissertation used 20,000 for fig. 5.11)."});
    out.push_back(ReportParagraph{
        "Each finding states the dissertation's claim, the values measured here and the "
        "comparisons that check it: it holds when all of them do, partly when some do."});
    return out;
}

ReportSection everyRun(const ExperimentSuite& suite, const ReproduceOptions& o,
                       const ReproduceResult& res, ResultTable& all) {
    all.headers = {"run",     "fig.",  "scene",           "integrator",
                   "size",    "spp",   "caustic photons", "global photons",
                   "total s", "status"};
    for (const RunSpec& spec : suite.runs) {
        const RunOutput& r = res.runs.at(spec.id);
        const RenderSettings& rs = r.desc.render;
        all.rows.push_back(
            {spec.id, spec.figure, spec.scene, toString(rs.integrator),
             std::to_string(rs.width) + "x" + std::to_string(rs.height), std::to_string(rs.spp),
             std::to_string(rs.photons.caustic), std::to_string(rs.photons.global),
             r.result.ok ? fmtNumber(r.result.stats.number("phases", "total_s"), 4) : "-",
             r.result.ok ? (r.result.skipped ? "stored" : "rendered") : "not rendered"});
    }
    return {"Every run",
            {all, ReportParagraph{"Full-size EXR, PNG and stats of every run are in the output "
                                  "folder (" +
                                  o.outDir + ")."}}};
}

nlohmann::json runsJson(const ExperimentSuite& suite, const ReproduceOptions& o,
                        const ReproduceResult& res) {
    nlohmann::json runs = nlohmann::json::array();
    for (const RunSpec& spec : suite.runs) {
        const RunOutput& r = res.runs.at(spec.id);
        runs.push_back({{"id", spec.id},
                        {"scene", spec.scene},
                        {"figure", spec.figure},
                        {"caption", spec.caption},
                        {"overrides", spec.overrides.describe(o.ptSpp)},
                        {"rendered", r.result.ok},
                        {"stored", r.result.skipped}});
    }
    return runs;
}

} // namespace

ReproduceResult runExperiments(const ExperimentSuite& suite, const ReproduceOptions& o) {
    ReproduceResult res;
    std::error_code ec;
    fs::create_directories(o.outDir, ec);
    if (!renderRuns(suite, o, res)) return res;
    res.status = res.failures ? 1 : 0;

    Measurements& m = res.measurements;
    for (auto& [id, r] : res.runs) {
        m.texts["figure." + id] = r.spec->figure;
        m.texts["caption." + id] = r.spec->caption;
        m.set("caustic_photons." + id, double(r.desc.render.photons.caustic));
        m.set("spp." + id, double(r.desc.render.spp));
    }
    m.texts["machine"] = machine();
    m.texts["commit"] = o.commit.empty() ? "not given" : o.commit;
    m.texts["scale"] = fmtNumber(o.scale, 3);
    m.texts["scale_note"] =
        o.scale == 1.0 ? " (the dissertation's resolutions and photon counts)" : " (reduced)";

    fs::path results = o.results.empty() ? fs::path(o.outDir) / "results.md" : fs::path(o.results);
    PageWriter w{o, res, results.parent_path() / "results"};
    fs::create_directories(w.imgDir, ec);
    res.report.title = suite.title;
    res.report.preamble = preamble(o, res);
    for (const Experiment& e : suite.experiments) {
        for (const MeasureSpec& spec : e.measures)
            if (!takeMeasure(spec, res.runs, m))
                say(o, "experiment " + e.id + ": unknown measure \"" + spec.measure + "\"");
        if (std::none_of(e.runs.begin(), e.runs.end(),
                         [&](const std::string& id) { return rendered(res.runs, id); }))
            continue;
        ReportSection sec{e.title, {}};
        for (const PageSpec& p : e.page) w.page(p, sec.blocks);
        res.report.sections.push_back(std::move(sec));
    }
    // A summary of every finding first: the verdicts at a glance.
    ResultTable glance;
    glance.headers = {"section", "finding", "verdict"};
    for (const ReportSection& s : res.report.sections)
        for (const ReportBlock& b : s.blocks)
            if (auto* f = std::get_if<ReportFinding>(&b))
                glance.rows.push_back({s.title, f->title, toString(f->verdict)});
    if (!glance.rows.empty())
        res.report.sections.insert(res.report.sections.begin(),
                                   ReportSection{"Findings", {glance}});
    ResultTable all;
    res.report.sections.push_back(everyRun(suite, o, res, all));

    nlohmann::json json = res.report.toJson();
    json["runs"] = runsJson(suite, o, res);
    for (auto& [key, v] : m.values)
        json["values"][key] = {{"value", v.value}, {"std_error", v.stdError}};
    json["texts"] = m.texts;
    res.markdownPath = results.string();
    res.jsonPath = fs::path(results).replace_extension(".json").string();
    res.imageDir = w.imgDir.string();
    writeTextFile(res.markdownPath, res.report.toMarkdown());
    writeTextFile(res.jsonPath, json.dump(2) + "\n");
    writeTextFile((fs::path(o.outDir) / "runs.csv").string(), all.toCsv());
    return res;
}

ReproduceResult reproduceDissertation(const ReproduceOptions& o) {
    // The 32,512-face sphere mesh: written when missing (it is committed; this regenerates it).
    fs::path mesh = fs::path(o.scenes) / "data" / "uv_sphere_128.ply";
    if (!fs::exists(mesh)) {
        std::error_code ec;
        fs::create_directories(mesh.parent_path(), ec);
        writeUvSpherePly(mesh.string(), 128, 128, 1.0f);
        say(o, "wrote " + mesh.string() + " (" + std::to_string(uvSphereTriangleCount(128, 128)) +
                   " triangles)");
    }
    return runExperiments(dissertationSuite(), o);
}

} // namespace gpm
