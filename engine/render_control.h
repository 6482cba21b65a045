// What a caller hands a render (progress and log callbacks, a cancel flag) and what it gets back;
// below render.h so integrators can use them without including the entry point that includes them.
#pragma once

#include "core/image.h"
#include "core/stats.h"

#include <atomic>
#include <exception>
#include <functional>
#include <string>

namespace gpm {

struct RenderProgress {
    std::string phase;   // "build", "photons", "cluster", "merge", "render", ...
    double fraction = 0; // 0..1 within the phase
    double overall = 0;  // 0..1 over the whole render (best estimate)
};

enum class LogLevel { Debug, Info, Warn, Error };

struct RenderControl {
    // Called from worker threads, at most every ~100 ms; must be thread-safe and cheap.
    std::function<void(const RenderProgress&)> onProgress;
    std::function<void(LogLevel, const std::string&)> onLog;
    // Set to true from any thread to stop; render() then throws RenderCanceled.
    const std::atomic<bool>* cancel = nullptr;
    bool canceled() const { return cancel && cancel->load(std::memory_order_relaxed); }
};

struct RenderCanceled : std::exception {
    const char* what() const noexcept override { return "render canceled"; }
};

struct RenderResult {
    Image image; // linear Rec.709 RGB, plus AOV layers
    RenderStats stats;
};

} // namespace gpm
