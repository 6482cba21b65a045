// `gpm render SCENE -o DIR [--threads N] [--spp N] [--seed N] [--integrator pt|pm|gpm] [--float]
// [--passes N] [--time-limit S] [--target-error E] [--allow-paths DIR] [--max-memory-mb N]
// [--form summary|long]`: renders a scene (or every item of a catalog) to
// DIR/NAME.{exr,png,stats.json,stats.md} (and NAME.error.{svg,png} with passes), with a live
// progress bar on a terminal, and prints the render's stats table. Progressive renders replace
// their outputs as passes finish; Ctrl-C keeps the passes done.
#include "cli/commands.h"
#include "cli/signals.h"
#include "core/files.h"
#include "engine/memory_estimate.h"
#include "engine/render.h"
#include "experiments/convergence_plot.h"
#include "experiments/sample_map.h"
#include "experiments/stats_table.h"
#include "sceneformat/parser.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

namespace gpm::cli {
namespace {

struct RenderArgs {
    std::string scene;
    std::string outDir = ".";
    std::optional<uint32_t> threads, spp;
    std::optional<uint64_t> seed;
    std::optional<uint32_t> passes;
    std::optional<float> timeLimit, targetError;
    std::optional<bool> adaptive; // --adaptive / --no-adaptive
    std::string integrator;
    bool floatExr = false;
    std::vector<std::string> allowPaths;
    std::optional<uint64_t> maxMemoryMb; // refuse scenes whose estimated peak memory is larger
    std::string form = "summary";        // the stats table printed at the end
};

// Progress: a redrawn bar with ETA on a TTY, a log line per 10% and per phase otherwise.
class ProgressPrinter {
public:
    ProgressPrinter() : m_tty(::isatty(::fileno(stderr)) != 0), m_start(nowSeconds()) {}
    void update(const RenderProgress& p) {
        std::lock_guard<std::mutex> lk(m_mutex);
        double elapsed = nowSeconds() - m_start;
        double eta = p.overall > 0.01 ? elapsed * (1 - p.overall) / p.overall : -1;
        if (m_tty) {
            const int width = 30;
            int filled = int(p.overall * width + 0.5);
            std::string bar(size_t(std::clamp(filled, 0, width)), '#');
            bar.resize(width, '.');
            char etaText[32] = "--";
            if (eta >= 0) std::snprintf(etaText, sizeof etaText, "%.0fs", eta);
            std::string pass = describePass(p, true);
            if (!pass.empty()) pass = " " + pass;
            std::fprintf(stderr, "\r[%s] %3.0f%% %-8s%s %5.1fs elapsed, ETA %s   ", bar.c_str(),
                         p.overall * 100, p.phase.c_str(), pass.c_str(), elapsed, etaText);
            std::fflush(stderr);
            m_drawn = true;
        } else {
            int decile = int(p.overall * 10);
            // A progressive render changes phase every pass: a line per 10% only, with its pass.
            const bool newPhase = p.passesPlanned == 1 && p.phase != m_phase;
            if (newPhase || decile > m_decile) {
                std::string pass = describePass(p);
                if (!pass.empty()) pass = ", " + pass;
                std::fprintf(stderr, "progress: %s %.0f%% (%.1fs elapsed%s%s)\n", p.phase.c_str(),
                             p.overall * 100, elapsed,
                             eta >= 0 ? (", ETA " + std::to_string(int(eta)) + "s").c_str() : "",
                             pass.c_str());
                m_phase = p.phase;
                m_decile = decile;
            }
        }
    }
    void finish() {
        std::lock_guard<std::mutex> lk(m_mutex);
        if (m_tty && m_drawn) std::fprintf(stderr, "\n");
        m_drawn = false;
    }

private:
    std::mutex m_mutex;
    bool m_tty;
    double m_start;
    bool m_drawn = false;
    std::string m_phase;
    int m_decile = -1;
};

void printErrors(const std::vector<SceneError>& errors) {
    for (const SceneError& e : errors) std::fprintf(stderr, "%s\n", e.format().c_str());
}

int renderOne(SceneDesc desc, const RenderArgs& a, const std::string& name,
              const std::atomic<bool>* cancel) {
    if (a.threads) desc.render.threads = *a.threads;
    if (a.spp) desc.render.spp = *a.spp;
    if (a.seed) desc.render.seed = *a.seed;
    if (a.passes) desc.render.passes = *a.passes;
    // --time-limit or --target-error alone: passes until then (as the scene keys alone do).
    if ((a.timeLimit || a.targetError) && !a.passes && desc.render.passes == 1)
        desc.render.passes = kOpenEndedPasses;
    if (a.timeLimit) desc.render.timeLimit = *a.timeLimit;
    if (a.targetError) desc.render.targetError = *a.targetError;
    if (a.adaptive) desc.render.adaptive = *a.adaptive;
    if (!a.integrator.empty()) integratorFromString(a.integrator, desc.render.integrator);
    if (a.maxMemoryMb) {
        // The engine's estimate (engine/memory_estimate.h), checked before anything is allocated.
        const uint64_t need = estimateMemoryBytes(desc);
        const uint64_t limit = *a.maxMemoryMb << 20;
        if (need > limit) {
            std::fprintf(stderr,
                         "gpm: error: %s: estimated memory %.1f MiB (film, triangles, %llu "
                         "photons) exceeds --max-memory-mb %llu; lower render.photons or the "
                         "resolution\n",
                         name.c_str(), double(need) / (1024.0 * 1024.0),
                         (unsigned long long)(desc.render.integrator == IntegratorKind::Pt
                                                  ? 0
                                                  : desc.render.photons.caustic +
                                                        desc.render.photons.global),
                         (unsigned long long)*a.maxMemoryMb);
            return 3;
        }
    }
    ProgressPrinter progress;
    OutputOptions opt;
    opt.floatExr = a.floatExr;
    RenderControl control;
    control.cancel = cancel;
    // Progressive renders: the outputs so far, replaced atomically while it renders; Ctrl-C then
    // ends the render with the passes done.
    control.finishOnCancel = true;
    control.onPass = [&](const RenderResult& partial) {
        try {
            writeOutputs(partial, desc, a.outDir, name, opt);
            writeConvergencePlot(partial.stats, a.outDir, name);
            writeSampleMap(partial.image, a.outDir, name);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "gpm: warning: partial outputs not written: %s\n", e.what());
        }
    };
    control.onProgress = [&progress](const RenderProgress& p) { progress.update(p); };
    control.onLog = [&progress](LogLevel level, const std::string& msg) {
        if (level == LogLevel::Debug) return;
        progress.finish();
        std::fprintf(stderr, "%s: %s\n",
                     level == LogLevel::Error  ? "error"
                     : level == LogLevel::Warn ? "warning"
                                               : "info",
                     msg.c_str());
    };
    std::fprintf(stderr, "rendering %s (%s, %ux%u, %u spp)\n", name.c_str(),
                 toString(desc.render.integrator), desc.render.width, desc.render.height,
                 desc.render.spp);
    RenderResult result;
    try {
        result = render(desc, control);
    } catch (const RenderCanceled&) {
        progress.finish();
        std::fprintf(stderr, "gpm: render canceled\n");
        return 130;
    } catch (const std::exception& e) {
        progress.finish();
        std::fprintf(stderr, "gpm: error: %s\n", e.what());
        return 1;
    }
    progress.finish();
    const bool interrupted = result.stats.find("passes", "stop_reason") &&
                             result.stats.find("passes", "stop_reason")->value ==
                                 RenderStats::Value(std::string("canceled"));
    try {
        writeOutputs(result, desc, a.outDir, name, opt);
        writeConvergencePlot(result.stats, a.outDir, name);
        writeSampleMap(result.image, a.outDir, name); // NAME.samples.png, adaptive renders
    } catch (const std::exception& e) {
        std::fprintf(stderr, "gpm: error: %s\n", e.what());
        return 1;
    }
    // Every statistic is in NAME.stats.json and .stats.md; the terminal gets the table asked for.
    StatsTable table = statsTable({{name, "succeeded", {}, result.stats}}, *parseStatsForm(a.form));
    std::printf("%s", table.toMarkdown().c_str());
    std::filesystem::path base = std::filesystem::path(a.outDir) / name;
    std::printf("\nwrote %s.exr, %s.png, %s.stats.json, %s.stats.md\n", base.c_str(), base.c_str(),
                base.c_str(), base.c_str());
    const int64_t passes = int64_t(result.stats.number("passes", "passes", 1));
    if (passes > 1)
        std::printf(
            "%lld passes, stopped by %s; estimated relative RMSE %.3g (noise only)\n",
            (long long)passes,
            std::get<std::string>(result.stats.find("passes", "stop_reason")->value).c_str(),
            result.stats.number("passes", "est_relative_rmse"));
    if (result.stats.find("adaptive", "samples"))
        std::printf("adaptive sampling: %lld to %lld samples per pixel, %.0f%% of them in the "
                    "1%% of pixels with most (%s.samples.png)\n",
                    (long long)result.stats.number("adaptive", "min_pixel_samples"),
                    (long long)result.stats.number("adaptive", "max_pixel_samples"),
                    100 * result.stats.number("adaptive", "top1_share"), base.c_str());
    if (interrupted) {
        std::fprintf(stderr, "gpm: render canceled after %lld passes (outputs hold them)\n",
                     (long long)passes);
        return 130;
    }
    return 0;
}

int runRender(const RenderArgs& a) {
    if (!a.integrator.empty()) {
        IntegratorKind k;
        if (!integratorFromString(a.integrator, k)) {
            std::fprintf(stderr, "gpm: --integrator must be pt, pm or gpm (got \"%s\")\n",
                         a.integrator.c_str());
            return 2;
        }
    }
    ParseOptions opt;
    opt.allowedPaths = a.allowPaths;
    InterruptFlag interrupt;
    int status = 0;
    std::string stem = std::filesystem::path(a.scene).stem().string();
    if (isCatalogFile(a.scene)) {
        CatalogParseResult r = parseCatalogFile(a.scene, opt);
        printErrors(r.errors);
        if (r.hasErrors())
            status = 2;
        else
            for (const CatalogItem& item : r.items) {
                status = renderOne(item.scene, a, safeFileName(item.name, stem), interrupt.flag());
                if (status != 0) break;
            }
    } else {
        SceneParseResult r = parseSceneFile(a.scene, opt);
        printErrors(r.errors);
        if (!r.ok())
            status = 2;
        else
            status = renderOne(*r.scene, a, safeFileName(r.scene->name, stem), interrupt.flag());
    }
    return status;
}

} // namespace

void addRenderCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand(
        "render", "Render a scene (or every item of a catalog) to EXR, PNG and stats tables");
    cmd->add_option("scene", args->scene, "scene or catalog file")->required();
    cmd->add_option("-o,--output", args->outDir, "output folder (created if missing)");
    cmd->add_option("--threads", args->threads, "worker threads (0 = all cores)");
    cmd->add_option("--spp", args->spp, "samples per pixel (overrides render.spp)");
    cmd->add_option("--seed", args->seed, "random seed (overrides render.seed)");
    cmd->add_option("--passes", args->passes,
                    "progressive passes of --spp samples each, averaged (overrides render.passes)")
        ->check(CLI::Range(1, 1000000));
    cmd->add_option("--time-limit", args->timeLimit,
                    "seconds: start no pass predicted to end later (overrides render.time_limit; "
                    "passes until then, or with --passes whichever ends first)")
        ->check(CLI::Range(0.0, 604800.0));
    cmd->add_option("--target-error", args->targetError,
                    "stop once the estimated relative RMSE of the image is below this (overrides "
                    "render.target_error)")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_flag_function(
        "--adaptive,!--no-adaptive", [args](int64_t n) { args->adaptive = n > 0; },
        "after a few uniform passes, give camera samples to the pixels with the largest "
        "estimated error (overrides render.adaptive; default: on with --time-limit or "
        "--target-error)");
    cmd->add_option("--integrator", args->integrator,
                    "pt, pm or gpm (overrides render.integrator)");
    cmd->add_flag("--float", args->floatExr, "write 32-bit float EXR (default: half)");
    cmd->add_option("--allow-paths", args->allowPaths,
                    "folder that scene files may reference outside their own (repeatable)")
        ->allow_extra_args(false);
    cmd->add_option("--form", args->form,
                    "stats table printed: summary (one row) or long (a row per statistic)")
        ->check(CLI::IsMember({"summary", "long"}));
    cmd->add_option("--max-memory-mb", args->maxMemoryMb,
                    "refuse (exit 3) a scene whose estimated peak memory exceeds this, MiB");
    cmd->callback([args, &exitCode] { exitCode = runRender(*args); });
}

} // namespace gpm::cli
