// The engine's public entry point: render a SceneDesc to an image plus statistics.
#pragma once

#include "engine/image.h"
#include "engine/stats.h"
#include "sceneformat/scene_desc.h"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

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

// Renders `scene` with its own settings (callers apply CLI/API overrides to the desc first).
// Throws std::runtime_error with a readable message on unrenderable input.
RenderResult render(const SceneDesc& scene, const RenderControl& control = {});

// One integrator's render passes in timeRenderPasses.
struct RenderPassTimes {
    IntegratorKind integrator;
    RenderStats prepare;             // its photon pass and maps (phases, photons, grouping, memory)
    std::vector<double> wallSeconds; // one per round (the sum over its bands)
    std::vector<double> cpuSeconds;  // the process's CPU time over those passes (all threads)
    double queries = 0, reused = 0;  // photon-map estimates made and reused in the last round
    double nanSamples = 0;           // NaN/Inf samples caught in the last round
    Image image;                     // the last round's image
};

// The render passes of photon-mapping integrators (pm, gpm) over one scene, timed in alternation
// for a fair ratio on a shared machine: each integrator prepares once (its own photon pass; the
// same seed traces the same photons), then every round renders the image once per integrator,
// band by band (`bands` bands of whole tile rows (PixelLoopOptions::tileSize, 16 px)), the
// integrators' order flipping from band to band (ABBA), so the machine's load, which drifts within
// seconds, falls on all alike. For benchmarks (render_bench --alternate). Throws
// std::invalid_argument for an integrator without a photon pass (pt).
std::vector<RenderPassTimes> timeRenderPasses(const SceneDesc& scene,
                                              const std::vector<IntegratorKind>& integrators,
                                              int rounds, int bands = 1,
                                              const RenderControl& control = {});

// Writes DIR/NAME.exr (half RGB, or float), DIR/NAME.png (tone-mapped preview),
// DIR/NAME.stats.json and DIR/NAME.stats.md; each written to a temporary name and renamed.
struct OutputOptions {
    bool floatExr = false;
};
void writeOutputs(const RenderResult& result, const SceneDesc& scene, const std::string& dir,
                  const std::string& name, const OutputOptions& options = {});

const char* gpmVersion();

} // namespace gpm
