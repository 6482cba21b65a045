// `gpm study SCENE --methods pt,pm,gpm --budgets 1,2,4,8 -o DIR [--reference REF.exr]`: renders
// each method at rising budgets, measures wall time and error against a reference, and writes a
// table (Markdown + CSV) and error-against-time plots (PNG + SVG), resumable like `gpm catalog`.
//
// Budget b: pt renders b × --pt-spp samples per pixel; pm and gpm store b × --photons caustic
// photons (the global map scaled by the same factor) at the scene's spp, or at b × --photon-spp.
// Without --reference the reference is a pt render at --reference-spp, cached in DIR (reused while
// the scene is unchanged).
#include "cli/commands.h"
#include "experiments/batch.h"
#include "experiments/caustic_region.h"
#include "experiments/curves.h"
#include "experiments/image_metrics.h"
#include "experiments/plot.h"
#include "experiments/table.h"
#include "engine/output/output.h"
#include "sceneformat/parser.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace gpm::cli {
namespace {

namespace fs = std::filesystem;

struct StudyArgs {
    std::string scene;
    std::vector<std::string> methods = {"pt", "pm", "gpm"};
    std::vector<uint32_t> budgets = {1, 2, 4, 8, 16, 32};
    std::string outDir = ".";
    std::string reference;
    uint32_t referenceSpp = 0; // 0: 4 × the largest pt budget's spp
    uint32_t ptSpp = 1;
    uint64_t photons = 0;   // 0: the scene's caustic count / 8
    uint32_t photonSpp = 0; // pm/gpm spp per budget unit; 0: the scene's spp at every budget
    double scale = 1.0;
    std::optional<uint32_t> threads;
    std::vector<std::string> allowPaths;
    bool causticFocus = false; // caustic region: only its largest connected part (one focus)
};

struct Row {
    std::string method;
    uint32_t budget;
    uint32_t spp;
    uint64_t photons;
    double seconds, rmse, clampedRmse, relMse, causticRmse;
    std::optional<double> edge;
    bool skipped;
};

IntegratorKind kindOf(const std::string& m) {
    IntegratorKind k = IntegratorKind::Gpm;
    integratorFromString(m, k);
    return k;
}

// Caustic edge width: median 10-90 width along radial lines from the caustic region's centroid.
std::optional<double> causticEdge(const Image& im, const Mask& mask) {
    if (mask.count() < 4) return std::nullopt;
    auto c = centroid(im, &mask);
    if (!c) return std::nullopt;
    float radius = float(2.0 * std::sqrt(double(mask.count()) / M_PI)) + 4.0f;
    return radialEdgeWidth(im, *c, radius, 64);
}

int runStudy(const StudyArgs& a) {
    for (auto& m : a.methods)
        if (m != "pt" && m != "pm" && m != "gpm") {
            std::fprintf(stderr, "gpm: --methods: unknown method \"%s\" (pt, pm, gpm)\n",
                         m.c_str());
            return 2;
        }
    if (a.budgets.empty()) {
        std::fprintf(stderr, "gpm: --budgets: at least one budget\n");
        return 2;
    }
    ParseOptions opt;
    opt.allowedPaths = a.allowPaths;
    SceneParseResult r = parseSceneFile(a.scene, opt);
    for (auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
    if (!r.ok()) return 2;
    SceneDesc base = *r.scene;
    applyScale(base, a.scale);
    if (a.threads) base.render.threads = *a.threads;
    const uint64_t photonUnit =
        a.photons ? a.photons : std::max<uint64_t>(1000, base.render.photons.caustic / 8);
    const double globalRatio = base.render.photons.caustic ? double(base.render.photons.global) /
                                                                 base.render.photons.caustic
                                                           : 0;
    uint32_t maxBudget = 0;
    for (uint32_t b : a.budgets) maxBudget = std::max(maxBudget, b);
    std::error_code ec;
    fs::create_directories(a.outDir, ec);
    auto log = [](const std::string& tag) {
        return [tag](const std::string& l) {
            std::fprintf(stderr, "%s: %s\n", tag.c_str(), l.c_str());
        };
    };

    // Reference.
    Image ref;
    std::string refNote;
    if (!a.reference.empty()) {
        try {
            ref = readExr(a.reference);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "gpm: error: --reference: %s\n", e.what());
            return 2;
        }
        if (ref.width != int(base.render.width) || ref.height != int(base.render.height)) {
            std::fprintf(stderr, "gpm: error: reference is %dx%d, the scene renders %ux%u\n",
                         ref.width, ref.height, base.render.width, base.render.height);
            return 2;
        }
        refNote = a.reference;
    } else {
        SceneDesc rs = base;
        rs.render.integrator = IntegratorKind::Pt;
        rs.render.spp = a.referenceSpp ? a.referenceSpp : 4 * a.ptSpp * maxBudget;
        rs.render.seed = base.render.seed + 1000003; // independent of the study's pt renders
        std::fprintf(stderr, "reference: pt %u spp\n", rs.render.spp);
        BatchResult br =
            renderBatchItem({rs, a.outDir, "reference", true, nullptr}, log("reference"));
        if (!br.ok) {
            std::fprintf(stderr, "gpm: error: reference: %s\n", br.error.c_str());
            return 1;
        }
        ref = std::move(br.image);
        refNote = "pt " + std::to_string(rs.render.spp) + " spp, " + fmtNumber(br.wallSeconds, 3) +
                  " s (" + (fs::path(a.outDir) / "reference.exr").string() + ")";
    }

    std::vector<Row> rows;
    std::map<std::string, std::vector<Image>> images;
    for (const std::string& m : a.methods)
        for (uint32_t b : a.budgets) {
            SceneDesc s = base;
            s.render.integrator = kindOf(m);
            if (m == "pt") {
                s.render.spp = a.ptSpp * b;
            } else {
                s.render.photons.caustic = photonUnit * b;
                if (a.photonSpp) s.render.spp = a.photonSpp * b;
                s.render.photons.global =
                    uint64_t(std::llround(globalRatio * double(photonUnit * b)));
                if (std::find(s.render.aovs.begin(), s.render.aovs.end(), Aov::Caustic) ==
                    s.render.aovs.end())
                    s.render.aovs.push_back(Aov::Caustic);
            }
            std::string name = m + "_b" + std::to_string(b);
            BatchResult br = renderBatchItem({s, a.outDir, name, true, nullptr}, log(name));
            if (!br.ok) {
                std::fprintf(stderr, "gpm: error: %s: %s\n", name.c_str(), br.error.c_str());
                return 1;
            }
            Row row{m,
                    b,
                    s.render.spp,
                    m == "pt" ? 0 : s.render.photons.caustic,
                    br.stats.number("phases", "total_s", br.wallSeconds),
                    0,
                    0,
                    0,
                    NAN,
                    {},
                    br.skipped};
            row.rmse = gpm::rmse(br.image, ref);
            row.clampedRmse = gpm::clampedRmse(br.image, ref);
            row.relMse = relativeMse(br.image, ref);
            std::fprintf(stderr, "%s: %.2f s, RMSE %.4g%s\n", name.c_str(), row.seconds, row.rmse,
                         br.skipped ? " (stored)" : "");
            rows.push_back(row);
            images[m].push_back(std::move(br.image));
        }

    // Caustic region: as `gpm reproduce` takes it (causticRegion) from the largest budget's
    // photon-map render; without pm/gpm in the study there is none.
    std::optional<Mask> causticMask;
    for (const char* m : {"pm", "gpm"}) {
        auto it = images.find(m);
        if (it == images.end() || causticMask) continue;
        causticMask = causticRegion(it->second.back(), a.causticFocus);
    }
    std::optional<double> refEdge;
    if (causticMask && causticMask->count() > 0) {
        refEdge = causticEdge(ref, *causticMask);
        size_t k = 0;
        for (const std::string& m : a.methods)
            for (size_t i = 0; i < a.budgets.size(); ++i, ++k) {
                rows[k].causticRmse = gpm::rmse(images[m][i], ref, &*causticMask);
                rows[k].edge = causticEdge(images[m][i], *causticMask);
            }
    }

    ResultTable t;
    t.headers = {"method", "budget",       "spp",          "caustic photons", "time s",
                 "RMSE",   "clamped RMSE", "relative MSE", "caustic RMSE",    "caustic edge px"};
    for (auto& row : rows)
        t.rows.push_back({row.method, std::to_string(row.budget), std::to_string(row.spp),
                          row.photons ? std::to_string(row.photons) : "-", fmtNumber(row.seconds),
                          fmtNumber(row.rmse), fmtNumber(row.clampedRmse), fmtNumber(row.relMse),
                          fmtNumber(row.causticRmse), row.edge ? fmtNumber(*row.edge, 3) : "-"});
    std::vector<PlotSeries> series, causticSeries;
    std::map<std::string, ErrorCurve> curves;
    for (const std::string& m : a.methods) {
        PlotSeries s{m, {}, {}}, cs{m, {}, {}};
        for (auto& row : rows)
            if (row.method == m) {
                s.x.push_back(row.seconds);
                s.y.push_back(row.rmse);
                cs.x.push_back(row.seconds);
                cs.y.push_back(row.causticRmse);
                curves[m].time.push_back(row.seconds);
                curves[m].error.push_back(row.rmse);
            }
        series.push_back(s);
        causticSeries.push_back(cs);
    }
    PlotOptions po;
    po.logX = po.logY = true;
    po.title = "RMSE against wall time: " + base.name;
    po.xLabel = "wall time (s)";
    po.yLabel = "RMSE";
    fs::path out(a.outDir);
    writePlotPng((out / "study_rmse.png").string(), series, po);
    writePlotSvg((out / "study_rmse.svg").string(), series, po);
    if (causticMask) {
        po.title = "caustic-region RMSE against wall time: " + base.name;
        po.yLabel = "caustic RMSE";
        writePlotPng((out / "study_caustic_rmse.png").string(), causticSeries, po);
        writePlotSvg((out / "study_caustic_rmse.svg").string(), causticSeries, po);
    }

    // Who gets where first: targets at the worst and best errors any method reached.
    std::ostringstream md;
    md << "# Study: " << base.name << "\n\n";
    md << "Scene " << a.scene << " at scale " << a.scale << " (" << base.render.width << "x"
       << base.render.height << "); reference: " << refNote << ". Budget b: pt " << a.ptSpp
       << "·b spp; pm/gpm " << photonUnit << "·b caustic photons at "
       << (a.photonSpp ? std::to_string(a.photonSpp) + "·b" : std::to_string(base.render.spp))
       << " spp.";
    if (causticMask)
        md << " Caustic region: " << causticMask->count()
           << " px where the caustic layer exceeds 5% "
           << "of its 99.9th percentile" << (a.causticFocus ? ", largest connected part" : "")
           << (refEdge ? ", reference edge width " + fmtNumber(*refEdge, 3) + " px" : "") << ".";
    md << "\n\n" << t.toMarkdown() << "\n";
    // Per metric: the time each method needs to reach errors at the 90/50/10% quantiles of all
    // measured errors, and where curves cross.
    auto section = [&](const std::string& label, double Row::*field) {
        std::map<std::string, ErrorCurve> cv;
        std::vector<double> all;
        for (auto& row : rows) {
            cv[row.method].time.push_back(row.seconds);
            cv[row.method].error.push_back(row.*field);
            all.push_back(row.*field);
        }
        std::sort(all.begin(), all.end());
        md << "## Time to reach a " << label << "\n\n| " << label << " |";
        for (auto& m : a.methods) md << ' ' << m << " s |";
        md << " first |\n|---|";
        for (size_t i = 0; i <= a.methods.size(); ++i) md << "---|";
        md << "\n";
        for (double q : {0.9, 0.5, 0.1}) {
            double target = all[size_t(q * double(all.size() - 1))];
            md << "| " << fmtNumber(target) << " |";
            std::string first = "-";
            double best = INFINITY;
            for (auto& m : a.methods) {
                auto tt = timeToReach(cv[m], target);
                md << ' ' << (tt ? fmtNumber(*tt, 3) : "never") << " |";
                if (tt && *tt < best) best = *tt, first = m;
            }
            md << ' ' << first << " |\n";
        }
        md << "\nEach method's curve is its lower envelope (points sorted by time, the best error "
              "reached so far); a target counts as reached within "
           << fmtNumber(100 * kReachTolerance) << "% of it.\n";
        md << "\nCrossovers of the " << label << " curves (log-log interpolation):\n\n";
        bool any = false;
        for (size_t i = 0; i < a.methods.size(); ++i)
            for (size_t j = i + 1; j < a.methods.size(); ++j)
                for (auto& c : crossovers(cv[a.methods[i]], cv[a.methods[j]])) {
                    md << "- " << (c.aBecomesBetter ? a.methods[i] : a.methods[j]) << " overtakes "
                       << (c.aBecomesBetter ? a.methods[j] : a.methods[i]) << " at "
                       << fmtNumber(c.time, 3) << " s\n";
                    any = true;
                }
        // Without a crossing, say who leads over the whole overlap rather than nothing.
        for (size_t i = 0; i < a.methods.size(); ++i)
            for (size_t j = i + 1; j < a.methods.size(); ++j) {
                const ErrorCurve &ci = cv[a.methods[i]], &cj = cv[a.methods[j]];
                if (!crossovers(ci, cj).empty()) continue;
                if (auto iBetter = betterThroughout(ci, cj)) {
                    md << "- " << (*iBetter ? a.methods[i] : a.methods[j]) << " better than "
                       << (*iBetter ? a.methods[j] : a.methods[i]) << " over the whole overlap\n";
                    any = true;
                }
            }
        if (!any) md << "- none within the overlapping time ranges\n";
        md << "\n";
    };
    section("RMSE", &Row::rmse);
    section("clamped RMSE", &Row::clampedRmse);
    section("relative MSE", &Row::relMse);
    md << "Plots: study_rmse.png / .svg" << (causticMask ? ", study_caustic_rmse.png / .svg" : "")
       << ".\n";
    writeTextFile((out / "study.md").string(), md.str());
    writeTextFile((out / "study.csv").string(), t.toCsv());
    std::printf("%s\nwrote %s/study.md, study.csv, study_rmse.png, study_rmse.svg\n",
                md.str().c_str(), a.outDir.c_str());
    return 0;
}

} // namespace

void addStudyCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<StudyArgs>();
    CLI::App* cmd = app.add_subcommand(
        "study", "Error against time of pt, pm and gpm at rising budgets (tables and plots)");
    cmd->add_option("scene", args->scene, "scene file")->required();
    cmd->add_option("--methods", args->methods, "comma-separated: pt,pm,gpm")->delimiter(',');
    cmd->add_option("--budgets", args->budgets, "comma-separated budget multipliers")
        ->delimiter(',');
    cmd->add_option("-o,--output", args->outDir, "output folder (created if missing)");
    cmd->add_option("--reference", args->reference,
                    "reference EXR (default: a pt render cached in the output folder)");
    cmd->add_option("--reference-spp", args->referenceSpp,
                    "spp of the made reference (default 4 × the largest pt budget)");
    cmd->add_option("--pt-spp", args->ptSpp, "pt samples per pixel per budget unit (default 1)");
    cmd->add_option("--photons", args->photons,
                    "pm/gpm caustic photons per budget unit (default: the scene's / 8)");
    cmd->add_option(
        "--photon-spp", args->photonSpp,
        "pm/gpm samples per pixel per budget unit (default: the scene's spp throughout)");
    cmd->add_option("--scale", args->scale, "resolution × F, photon counts × F² (default 1)")
        ->check(CLI::Range(0.01, 4.0));
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_flag("--caustic-focus", args->causticFocus,
                  "caustic region: only its largest connected part (a single focus, e.g. the "
                  "glass sphere), as gpm reproduce takes it");
    cmd->add_option("--allow-paths", args->allowPaths, "extra folder scene files may reference")
        ->allow_extra_args(false);
    cmd->callback([args, &exitCode] { exitCode = runStudy(*args); });
}

} // namespace gpm::cli
