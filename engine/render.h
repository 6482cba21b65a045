// The engine's public entry point: render a SceneDesc to an image plus statistics.
#pragma once

#include "core/image.h"
#include "core/stats.h"
#include "core/version.h"
#include "engine/output/output.h"
#include "engine/render_control.h"
#include "scenedesc/scene_desc.h"

#include <string>
#include <vector>

namespace gpm {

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

} // namespace gpm
