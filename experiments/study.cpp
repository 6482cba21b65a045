// The convergence study: renders, errors against the reference, time-to-error tables and plots.
#include "experiments/study.h"

#include "engine/output/output.h"
#include "engine/render.h"
#include "experiments/batch.h"
#include "experiments/caustic_region.h"
#include "experiments/curves.h"
#include "experiments/image_metrics.h"
#include "experiments/plot.h"
#include "experiments/sample_map.h"
#include "sceneformat/parser.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

namespace gpm {
namespace {

namespace fs = std::filesystem;

// A method is an integrator, optionally with "+adaptive" (render.adaptive: true; without it the
// study samples uniformly, whatever the default for time-limited renders).
constexpr const char* kAdaptiveSuffix = "+adaptive";
bool isAdaptive(const std::string& m) {
    const std::string suffix = kAdaptiveSuffix;
    return m.size() > suffix.size() &&
           m.compare(m.size() - suffix.size(), suffix.size(), suffix) == 0;
}
std::string integratorOf(const std::string& m) {
    return isAdaptive(m) ? m.substr(0, m.size() - std::string(kAdaptiveSuffix).size()) : m;
}
IntegratorKind kindOf(const std::string& m) {
    IntegratorKind k = IntegratorKind::Gpm;
    integratorFromString(integratorOf(m), k);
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

std::function<void(const std::string&)> tagged(const StudyOptions& o, const std::string& tag) {
    return [&o, tag](const std::string& l) {
        if (o.log) o.log(tag + ": " + l);
    };
}

// Per metric: the time each method needs to reach errors at the 90/50/10% quantiles of all
// measured errors, and where curves cross (or who leads over the whole overlap).
ReportSection timeToReach(const StudyOptions& a, const std::vector<StudyRow>& rows,
                          const std::string& label, double StudyRow::*field) {
    std::map<std::string, ErrorCurve> cv;
    std::vector<double> all;
    for (auto& row : rows) {
        cv[row.method].time.push_back(row.seconds);
        cv[row.method].error.push_back(row.*field);
        all.push_back(row.*field);
    }
    std::sort(all.begin(), all.end());
    ResultTable t;
    t.headers.push_back(label);
    for (auto& m : a.methods) t.headers.push_back(m + " s");
    t.headers.push_back("first");
    for (double q : {0.9, 0.5, 0.1}) {
        double target = all[size_t(q * double(all.size() - 1))];
        std::vector<std::string> row = {fmtNumber(target)};
        std::string first = "-";
        double best = INFINITY;
        for (auto& m : a.methods) {
            auto tt = gpm::timeToReach(cv[m], target);
            row.push_back(tt ? fmtNumber(*tt, 3) : "never");
            if (tt && *tt < best) best = *tt, first = m;
        }
        row.push_back(first);
        t.rows.push_back(row);
    }
    ReportList cross;
    for (size_t i = 0; i < a.methods.size(); ++i)
        for (size_t j = i + 1; j < a.methods.size(); ++j)
            for (auto& c : crossovers(cv[a.methods[i]], cv[a.methods[j]]))
                cross.items.push_back((c.aBecomesBetter ? a.methods[i] : a.methods[j]) +
                                      " overtakes " +
                                      (c.aBecomesBetter ? a.methods[j] : a.methods[i]) + " at " +
                                      fmtNumber(c.time, 3) + " s");
    // Without a crossing, say who leads over the whole overlap rather than nothing.
    for (size_t i = 0; i < a.methods.size(); ++i)
        for (size_t j = i + 1; j < a.methods.size(); ++j) {
            const ErrorCurve &ci = cv[a.methods[i]], &cj = cv[a.methods[j]];
            if (!crossovers(ci, cj).empty()) continue;
            if (auto iBetter = betterThroughout(ci, cj))
                cross.items.push_back((*iBetter ? a.methods[i] : a.methods[j]) + " better than " +
                                      (*iBetter ? a.methods[j] : a.methods[i]) +
                                      " over the whole overlap");
        }
    if (cross.items.empty()) cross.items.push_back("none within the overlapping time ranges");
    return {"Time to reach a " + label,
            {t,
             ReportParagraph{"Each method's curve is its lower envelope (points sorted by time, "
                             "the best error reached so far); a target counts as reached within " +
                             fmtNumber(100 * kReachTolerance) + "% of it."},
             ReportParagraph{"Crossovers of the " + label + " curves (log-log interpolation):"},
             cross}};
}

void writePlots(const StudyOptions& a, const std::vector<StudyRow>& rows, const std::string& name,
                bool caustic) {
    std::vector<PlotSeries> series, causticSeries;
    for (const std::string& m : a.methods) {
        PlotSeries s{m, {}, {}}, cs{m, {}, {}};
        for (auto& row : rows)
            if (row.method == m) {
                s.x.push_back(row.seconds);
                s.y.push_back(row.rmse);
                cs.x.push_back(row.seconds);
                cs.y.push_back(row.causticRmse);
            }
        series.push_back(s);
        causticSeries.push_back(cs);
    }
    PlotOptions po;
    po.logX = po.logY = true;
    po.title = "RMSE against wall time: " + name;
    po.xLabel = "wall time (s)";
    po.yLabel = "RMSE";
    fs::path out(a.outDir);
    writePlotPng((out / "study_rmse.png").string(), series, po);
    writePlotSvg((out / "study_rmse.svg").string(), series, po);
    if (caustic) {
        po.title = "caustic-region RMSE against wall time: " + name;
        po.yLabel = "caustic RMSE";
        writePlotPng((out / "study_caustic_rmse.png").string(), causticSeries, po);
        writePlotSvg((out / "study_caustic_rmse.svg").string(), causticSeries, po);
    }
}

// A method's scene at budget 1 (pt: ptSpp; pm/gpm: photonUnit caustic photons, the caustic AOV).
SceneDesc budgetScene(const StudyOptions& a, const SceneDesc& base, const std::string& m,
                      uint64_t photonUnit, double globalRatio, uint32_t b) {
    SceneDesc s = base;
    s.render.integrator = kindOf(m);
    s.render.adaptive = isAdaptive(m);
    if (integratorOf(m) == "pt") {
        s.render.spp = a.ptSpp * b;
    } else {
        s.render.photons.caustic = photonUnit * b;
        if (a.photonSpp) s.render.spp = a.photonSpp * b;
        s.render.photons.global = uint64_t(std::llround(globalRatio * double(photonUnit * b)));
        if (std::find(s.render.aovs.begin(), s.render.aovs.end(), Aov::Caustic) ==
            s.render.aovs.end())
            s.render.aovs.push_back(Aov::Caustic);
    }
    return s;
}

StudyRow measuredRow(const std::string& m, uint32_t budget, uint32_t spp, uint64_t photons,
                     double seconds, const Image& image, const Image& ref) {
    StudyRow row;
    row.method = m, row.budget = budget, row.spp = spp, row.photons = photons;
    row.seconds = seconds;
    row.rmse = gpm::rmse(image, ref);
    row.clampedRmse = gpm::clampedRmse(image, ref);
    row.relMse = relativeMse(image, ref);
    row.causticRmse = NAN;
    return row;
}

// The progressive study: per method one render in passes of budget 1's work, read after the
// passes (or within the seconds) each budget names; its final image is written as METHOD.exr.
bool runProgressive(const StudyOptions& a, const SceneDesc& base, uint64_t photonUnit,
                    double globalRatio, const Image& ref, StudyResult& res,
                    std::map<std::string, std::vector<Image>>& images) {
    std::vector<uint32_t> budgets = a.budgets;
    std::sort(budgets.begin(), budgets.end());
    const bool seconds = a.mode == StudyOptions::Mode::Seconds;
    for (const std::string& m : a.methods) {
        SceneDesc s = budgetScene(a, base, m, photonUnit, globalRatio, 1);
        if (seconds) {
            s.render.passes = 1000000;
            s.render.timeLimit = float(budgets.back());
        } else {
            s.render.passes = budgets.back();
        }
        struct Reading {
            uint32_t passes = 0;
            double seconds = 0;
            Image image;
        };
        std::vector<Reading> readings; // one per budget, ascending
        Reading last;
        RenderControl c;
        c.cancel = a.cancel;
        c.onPassInterval = 0;
        c.onPass = [&](const RenderResult& r) {
            Reading now{uint32_t(r.stats.number("passes", "passes")),
                        r.stats.number("phases", "total_s"), r.image};
            if (seconds) {
                // A budget of T s reads the passes done by T (the first pass if it ends later).
                while (readings.size() < budgets.size() && now.seconds > budgets[readings.size()])
                    readings.push_back(last.passes ? last : now);
            } else if (readings.size() < budgets.size() && now.passes == budgets[readings.size()]) {
                readings.push_back(now);
            }
            last = std::move(now);
        };
        RenderResult final;
        try {
            final = render(s, c);
        } catch (const std::exception& e) {
            res.error = "error: " + m + ": " + e.what();
            return false;
        }
        writeOutputs(final, s, a.outDir, m);
        writeSampleMap(final.image, a.outDir, m); // METHOD.samples.png for +adaptive
        while (readings.size() < budgets.size()) readings.push_back(last);
        for (size_t i = 0; i < budgets.size(); ++i) {
            const Reading& rd = readings[i];
            const uint64_t photons = integratorOf(m) == "pt" ? 0 : photonUnit * rd.passes;
            StudyRow row = measuredRow(m, budgets[i], s.render.spp * rd.passes, photons, rd.seconds,
                                       rd.image, ref);
            char line[160];
            std::snprintf(line, sizeof line, "%s at %u %s: %u passes, %.2f s, RMSE %.4g", m.c_str(),
                          budgets[i], seconds ? "s" : "passes", rd.passes, row.seconds, row.rmse);
            if (a.log) a.log(line);
            res.rows.push_back(row);
            images[m].push_back(rd.image);
        }
    }
    return true;
}

} // namespace

StudyResult runStudy(const StudyOptions& a) {
    StudyResult res;
    auto fail = [&res](int status, const std::string& error) {
        res.status = status, res.error = error;
        return res;
    };
    for (auto& m : a.methods)
        if (const std::string i = integratorOf(m); i != "pt" && i != "pm" && i != "gpm")
            return fail(2, "--methods: unknown method \"" + m +
                               "\" (pt, pm, gpm, each optionally +adaptive)");
    if (a.budgets.empty()) return fail(2, "--budgets: at least one budget");
    ParseOptions opt;
    opt.allowedPaths = a.allowPaths;
    SceneParseResult r = parseSceneFile(a.scene, opt);
    for (auto& e : r.errors)
        if (a.log) a.log(e.format());
    if (!r.ok()) return fail(2, "");
    SceneDesc base = *r.scene;
    applyScale(base, a.scale);
    if (a.threads) base.render.threads = *a.threads;
    const uint64_t photonUnit =
        a.photons ? a.photons : std::max<uint64_t>(1000, base.render.photons.caustic / 8);
    const double globalRatio = base.render.photons.caustic ? double(base.render.photons.global) /
                                                                 double(base.render.photons.caustic)
                                                           : 0;
    uint32_t maxBudget = 0;
    for (uint32_t b : a.budgets) maxBudget = std::max(maxBudget, b);
    std::error_code ec;
    fs::create_directories(a.outDir, ec);

    // Reference.
    Image ref;
    if (!a.reference.empty()) {
        try {
            ref = readExr(a.reference);
        } catch (const std::exception& e) {
            return fail(2, std::string("error: --reference: ") + e.what());
        }
        if (ref.width != int(base.render.width) || ref.height != int(base.render.height))
            return fail(2, "error: reference is " + std::to_string(ref.width) + "x" +
                               std::to_string(ref.height) + ", the scene renders " +
                               std::to_string(base.render.width) + "x" +
                               std::to_string(base.render.height));
        res.referenceNote = a.reference;
    } else {
        SceneDesc rs = base;
        rs.render.integrator = IntegratorKind::Pt;
        rs.render.spp = a.referenceSpp ? a.referenceSpp : 4 * a.ptSpp * maxBudget;
        rs.render.seed = base.render.seed + 1000003; // independent of the study's pt renders
        if (a.log) a.log("reference: pt " + std::to_string(rs.render.spp) + " spp");
        BatchResult br =
            renderBatchItem({rs, a.outDir, "reference", true, a.cancel}, tagged(a, "reference"));
        if (!br.ok) return fail(1, "error: reference: " + br.error);
        ref = std::move(br.image);
        res.referenceNote = "pt " + std::to_string(rs.render.spp) + " spp, " +
                            fmtNumber(br.wallSeconds, 3) + " s (" +
                            (fs::path(a.outDir) / "reference.exr").string() + ")";
    }

    std::map<std::string, std::vector<Image>> images;
    if (a.mode != StudyOptions::Mode::Scaled &&
        !runProgressive(a, base, photonUnit, globalRatio, ref, res, images))
        return fail(1, res.error);
    for (const std::string& m : a.methods)
        for (uint32_t b : a.budgets) {
            if (a.mode != StudyOptions::Mode::Scaled) break; // read from the passes above
            SceneDesc s = budgetScene(a, base, m, photonUnit, globalRatio, b);
            std::string name = m + "_b" + std::to_string(b);
            BatchResult br = renderBatchItem({s, a.outDir, name, true, a.cancel}, tagged(a, name));
            if (!br.ok) return fail(1, "error: " + name + ": " + br.error);
            StudyRow row = measuredRow(
                m, b, s.render.spp, integratorOf(m) == "pt" ? 0 : s.render.photons.caustic,
                br.stats.number("phases", "total_s", br.wallSeconds), br.image, ref);
            row.skipped = br.skipped;
            char line[160];
            std::snprintf(line, sizeof line, "%s: %.2f s, RMSE %.4g%s", name.c_str(), row.seconds,
                          row.rmse, br.skipped ? " (stored)" : "");
            if (a.log) a.log(line);
            res.rows.push_back(row);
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
    if (causticMask && causticMask->count() > 0) {
        res.referenceEdge = causticEdge(ref, *causticMask);
        size_t k = 0;
        for (const std::string& m : a.methods)
            for (size_t i = 0; i < a.budgets.size(); ++i, ++k) {
                res.rows[k].causticRmse = gpm::rmse(images[m][i], ref, &*causticMask);
                res.rows[k].edge = causticEdge(images[m][i], *causticMask);
            }
    }
    if (causticMask) res.causticRegionPixels = causticMask->count();

    ResultTable& t = res.table;
    t.headers = {"method", "budget",       "spp",          "caustic photons", "time s",
                 "RMSE",   "clamped RMSE", "relative MSE", "caustic RMSE",    "caustic edge px"};
    for (auto& row : res.rows)
        t.rows.push_back({row.method, std::to_string(row.budget), std::to_string(row.spp),
                          row.photons ? std::to_string(row.photons) : "-", fmtNumber(row.seconds),
                          fmtNumber(row.rmse), fmtNumber(row.clampedRmse), fmtNumber(row.relMse),
                          fmtNumber(row.causticRmse), row.edge ? fmtNumber(*row.edge, 3) : "-"});
    writePlots(a, res.rows, base.name, causticMask.has_value());

    std::string intro =
        "Scene " + a.scene + " at scale " + fmtNumber(a.scale, 6) + " (" +
        std::to_string(base.render.width) + "x" + std::to_string(base.render.height) +
        "); reference: " + res.referenceNote + ". " +
        (a.mode == StudyOptions::Mode::Scaled
             ? "Budget b: pt " + std::to_string(a.ptSpp) + "·b spp; pm/gpm " +
                   std::to_string(photonUnit) + "·b caustic photons at " +
                   (a.photonSpp ? std::to_string(a.photonSpp) + "·b"
                                : std::to_string(base.render.spp)) +
                   " spp."
             : "Progressive: one render per method in passes of pt " + std::to_string(a.ptSpp) +
                   " spp, pm/gpm " + std::to_string(photonUnit) + " caustic photons at " +
                   std::to_string(a.photonSpp ? a.photonSpp : base.render.spp) +
                   " spp; budget b is " +
                   (a.mode == StudyOptions::Mode::Passes ? "its first b passes"
                                                         : "the passes done within b seconds") +
                   " (docs/progressive.md).");
    if (causticMask)
        intro += " Caustic region: " + std::to_string(causticMask->count()) +
                 " px where the caustic layer exceeds 5% of its 99.9th percentile" +
                 (a.causticFocus ? ", largest connected part" : "") +
                 (res.referenceEdge
                      ? ", reference edge width " + fmtNumber(*res.referenceEdge, 3) + " px"
                      : "") +
                 ".";
    Report& rep = res.report;
    rep.title = "Study: " + base.name;
    rep.preamble = {ReportParagraph{intro}, t};
    rep.sections = {timeToReach(a, res.rows, "RMSE", &StudyRow::rmse),
                    timeToReach(a, res.rows, "clamped RMSE", &StudyRow::clampedRmse),
                    timeToReach(a, res.rows, "relative MSE", &StudyRow::relMse)};
    rep.sections.back().blocks.push_back(
        ReportParagraph{std::string("Plots: study_rmse.png / .svg") +
                        (causticMask ? ", study_caustic_rmse.png / .svg" : "") + "."});
    fs::path out(a.outDir);
    writeTextFile((out / "study.md").string(), rep.toMarkdown());
    writeTextFile((out / "study.csv").string(), t.toCsv());
    writeTextFile((out / "study.json").string(), rep.toJson().dump(2) + "\n");
    return res;
}

} // namespace gpm
