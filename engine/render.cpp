// gpm::render: builds the Scene, decides spectral vs RGB, runs the chosen integrator inside a
// TBB arena with the requested thread count, and completes the statistics.
#include "engine/render.h"

#include "engine/integrators/integrator.h"
#include "engine/integrators/pm/pm_integrator.h"
#include "engine/scene/scene.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

namespace gpm {

namespace {

void appendStats(RenderStats& into, const RenderStats& from) {
    for (auto& e : from.entries()) into.set(e.section, e.key, e.value, e.unit);
    for (auto& e : from.effects()) into.effect(e.name, e.simulated, e.reason);
    for (auto& w : from.warnings()) into.warn(w);
}

SpectralContext decideSpectral(const SceneDesc& desc, RenderStats& stats) {
    SpectralContext sc;
    std::string dispersive;
    for (auto& m : desc.materials)
        if (m.type == MaterialType::Dielectric && m.ior.dispersive()) {
            dispersive = m.name;
            break;
        }
    switch (desc.render.spectral) {
    case SpectralMode::On:
        sc.mode = ColorMode::Spectral;
        stats.effect("spectral", true, "render.spectral: on");
        break;
    case SpectralMode::Off:
        sc.mode = ColorMode::Rgb;
        stats.effect("spectral", false,
                     dispersive.empty() ? "render.spectral: off"
                                        : "render.spectral: off (dispersion of \"" + dispersive +
                                              "\" not rendered; IOR at 589.3 nm)");
        break;
    case SpectralMode::Auto:
        if (desc.hasDispersiveMaterial()) {
            sc.mode = ColorMode::Spectral;
            stats.effect("spectral", true,
                         "auto: dispersive material \"" + dispersive + "\" present");
        } else {
            sc.mode = ColorMode::Rgb;
            stats.effect("spectral", false, "auto: no dispersive material");
        }
        break;
    }
    return sc;
}

void validate(const SceneDesc& d) {
    if (d.render.width == 0 || d.render.height == 0)
        throw std::runtime_error("render: width and height must be positive");
    for (size_t i = 0; i < d.objects.size(); ++i)
        if (d.objects[i].materialIndex >= d.materials.size())
            throw std::runtime_error("objects[" + std::to_string(i) + "]: material index " +
                                     std::to_string(d.objects[i].materialIndex) + " out of range");
}

// render.threads, or every core the process may use.
int threadsFor(const SceneDesc& d) {
    return d.render.threads > 0 ? int(d.render.threads) : tbb::this_task_arena::max_concurrency();
}

} // namespace

RenderResult render(const SceneDesc& desc, const RenderControl& control) {
    validate(desc);
    double t0 = nowSeconds();
    RenderStats pre;
    pre.set("scene", "name", desc.name);
    pre.set("scene", "integrator", std::string(toString(desc.render.integrator)));
    pre.set("scene", "width", int64_t(desc.render.width), "px");
    pre.set("scene", "height", int64_t(desc.render.height), "px");
    pre.set("scene", "spp", int64_t(desc.render.spp), "");
    pre.set("scene", "seed", int64_t(desc.render.seed), "");
    if (!desc.ignoredForIntegrator.empty()) {
        std::string s;
        for (auto& k : desc.ignoredForIntegrator) s += (s.empty() ? "" : ", ") + k;
        pre.set("scene", "ignored_for_integrator", s);
    }
    SpectralContext sc = decideSpectral(desc, pre);

    // Fail early (before building) when the integrator is not in this build.
    std::unique_ptr<Integrator> integrator = makeIntegrator(desc.render.integrator);

    const int threads = threadsFor(desc);
    tbb::task_arena arena(threads);
    RenderResult result;
    arena.execute([&] {
        if (control.onProgress) control.onProgress({"build", 0.0, 0.0});
        Scene scene(desc, sc);
        pre.set("phases", "build_s", scene.buildSeconds(), "s");
        pre.set("scene", "objects", int64_t(scene.objects().size()), "");
        pre.set("scene", "triangles", int64_t(scene.triangleCount()), "");
        pre.set("scene", "facets", int64_t(scene.facetCount()), "");
        pre.set("scene", "lights", int64_t(scene.lights().size()), "");
        if (control.onLog)
            control.onLog(LogLevel::Info, "scene built: " + std::to_string(scene.triangleCount()) +
                                              " triangles, " +
                                              (sc.spectral() ? "spectral" : "RGB"));
        RenderResult r = integrator->render(scene, desc, control);
        result.image = std::move(r.image);
        appendStats(pre, r.stats);
    });
    result.stats = pre;
    RenderStats& stats = result.stats;

    // Last line of defence: no NaN/Inf pixel leaves the engine (integrators should have caught
    // every bad sample already; a non-zero count here is a bug worth seeing in the stats).
    int64_t badPixels = 0;
    auto scrub = [&](std::vector<Vec3f>& px) {
        for (auto& p : px)
            if (!isFinite(p)) {
                p = Vec3f(0, 0, 0);
                ++badPixels;
            }
    };
    scrub(result.image.pixels);
    for (auto& [name, layer] : result.image.aovs) scrub(layer);
    stats.set("image", "nan_inf_pixels", badPixels, "px");
    stats.set("image", "nan_samples", int64_t(stats.number("counts", "nan_samples")), "samples");
    stats.set("phases", "total_s", nowSeconds() - t0, "s");
    stats.set("memory", "peak_rss", peakRssBytes(), "B");
    stats.set("counts", "threads", int64_t(threads), "");
    if (control.onProgress) control.onProgress({"done", 1.0, 1.0});
    return result;
}

std::vector<RenderPassTimes> timeRenderPasses(const SceneDesc& desc,
                                              const std::vector<IntegratorKind>& integrators,
                                              int rounds, int bands, const RenderControl& control) {
    validate(desc);
    RenderStats scratch;
    SpectralContext sc = decideSpectral(desc, scratch);
    std::vector<std::unique_ptr<Integrator>> owned;
    std::vector<PhotonMapIntegrator*> pms;
    std::vector<SceneDesc> descs;
    for (IntegratorKind k : integrators) {
        owned.push_back(makeIntegrator(k));
        auto* pm = dynamic_cast<PhotonMapIntegrator*>(owned.back().get());
        if (!pm)
            throw std::invalid_argument(std::string("timeRenderPasses: ") + toString(k) +
                                        " has no photon pass to prepare");
        pms.push_back(pm);
        descs.push_back(desc);
        descs.back().render.integrator = k;
    }
    // Bands of whole tile rows (renderPass uses PixelLoopOptions' tile size), so each band
    // renders what the whole image would there.
    const int tile = PixelLoopOptions{}.tileSize;
    const int H = int(desc.render.height), tileRows = (H + tile - 1) / tile;
    bands = std::clamp(bands, 1, std::max(1, tileRows));
    std::vector<RenderPassTimes> out(integrators.size());
    tbb::task_arena arena(threadsFor(desc));
    arena.execute([&] {
        Scene scene(desc, sc);
        for (size_t i = 0; i < pms.size(); ++i) {
            out[i].integrator = integrators[i];
            pms[i]->preparePass(scene, descs[i], control, out[i].prepare);
        }
        for (int r = 0; r < rounds; ++r) {
            for (RenderPassTimes& t : out) {
                t.wallSeconds.push_back(0), t.cpuSeconds.push_back(0);
                t.queries = t.reused = t.nanSamples = 0;
                t.image = Image(int(desc.render.width), H);
            }
            for (int b = 0; b < bands; ++b) {
                const int y0 = std::min(H, tileRows * b / bands * tile);
                const int y1 = std::min(H, tileRows * (b + 1) / bands * tile);
                for (size_t j = 0; j < pms.size(); ++j) {
                    const size_t i = (r * bands + b) % 2 == 0 ? j : pms.size() - 1 - j; // ABBA
                    RenderStats st;
                    const double t0 = nowSeconds();
                    const std::clock_t c0 = std::clock();
                    Image img = pms[i]->renderPass(scene, descs[i], control, st, y0, y1);
                    out[i].cpuSeconds.back() += double(std::clock() - c0) / CLOCKS_PER_SEC;
                    out[i].wallSeconds.back() += nowSeconds() - t0;
                    out[i].queries += st.number("photons", "queries");
                    out[i].reused += st.number("photons", "reused_estimates");
                    out[i].nanSamples += st.number("counts", "nan_samples");
                    for (size_t k = size_t(y0) * img.width; k < size_t(y1) * img.width; ++k)
                        out[i].image.pixels[k] = img.pixels[k];
                }
            }
        }
    });
    return out;
}

} // namespace gpm
