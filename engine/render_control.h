// What a caller hands a render (progress and log callbacks, a cancel flag) and what it gets back;
// below render.h so integrators can use them without including the entry point that includes them.
#pragma once

#include "core/image.h"
#include "core/stats.h"

#include <atomic>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>

namespace gpm {

struct RenderResult;

struct RenderProgress {
    std::string phase;   // "build", "photons", "cluster", "merge", "render", ...
    double fraction = 0; // 0..1 within the phase
    double overall = 0;  // 0..1 over the whole render (best estimate)
    // Progressive renders (render.passes, render.time_limit): the pass under way (1-based), the
    // passes planned (0 when a time limit or target error ends the render first), the time
    // budget (s, 0 = none) and the estimated relative RMSE after the last pass (< 0: unknown).
    uint32_t pass = 1, passesPlanned = 1;
    double timeBudget = 0;
    double estimatedError = -1;
};

// A progressive render's pass in words, as the CLI and the job queue show it: "pass 3/16,
// estimated error 0.021" ("pass 3" on a time budget, the error from the second pass on);
// `compact` gives "pass 3/16 err 0.021" for a progress bar. Empty for a one-pass render.
inline std::string describePass(const RenderProgress& p, bool compact = false) {
    if (p.passesPlanned == 1) return "";
    std::string s = "pass " + std::to_string(p.pass);
    if (p.passesPlanned > 1) s += "/" + std::to_string(p.passesPlanned);
    if (p.estimatedError >= 0) {
        char e[48];
        std::snprintf(e, sizeof e, compact ? " err %.2g" : ", estimated error %.3g",
                      p.estimatedError);
        s += e;
    }
    return s;
}

enum class LogLevel { Debug, Info, Warn, Error };

struct RenderControl {
    // Called from worker threads, at most every ~100 ms; must be thread-safe and cheap.
    std::function<void(const RenderProgress&)> onProgress;
    std::function<void(LogLevel, const std::string&)> onLog;
    // Set to true from any thread to stop; render() then throws RenderCanceled.
    const std::atomic<bool>* cancel = nullptr;
    bool canceled() const { return cancel && cancel->load(std::memory_order_relaxed); }
    // Called after every pass of a progressive render with the mean of the passes so far and the
    // stats to date (convergence table included), from the rendering thread: callers write their
    // outputs here (atomically) so a reader sees the image improve.
    std::function<void(const RenderResult&)> onPass;
    double onPassInterval = 1.0; // seconds between onPass calls at least (0: after every pass)
    // Called after every pass (a single-pass render's too) with that pass's own image, before it
    // joins the sums, from the rendering thread: for callers that measure scatter between passes
    // (the grader's jackknife). Not called for adaptive renders, whose passes cover some pixels.
    std::function<void(uint32_t pass, const Image& image)> onPassImage;
    // With passes done, a cancel ends the render with them (stop reason "canceled") instead of
    // throwing RenderCanceled: the CLI keeps what Ctrl-C interrupted; the job queue does not.
    bool finishOnCancel = false;
    // The time-limit rule's clock (seconds, any origin); null = the steady clock. Tests fake it.
    std::function<double()> clock;
    double now() const;
};

struct RenderCanceled : std::exception {
    const char* what() const noexcept override { return "render canceled"; }
};

struct RenderResult {
    Image image; // linear Rec.709 RGB, plus AOV layers
    RenderStats stats;
};

inline double RenderControl::now() const {
    return clock ? clock() : nowSeconds();
}

} // namespace gpm
