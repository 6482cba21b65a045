// gpm::render: builds the Scene, decides spectral vs RGB, runs the chosen integrator inside a
// TBB arena with the requested thread count, and completes the statistics.
#include "engine/render.h"

#include "engine/integrators/integrator.h"
#include "engine/integrators/pm/pm_integrator.h"
#include "engine/progressive/adaptive_sampler.h"
#include "engine/progressive/pass_accumulator.h"
#include "engine/progressive/pass_schedule.h"
#include "engine/render_stats.h"
#include "engine/scene/scene.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

namespace gpm {

namespace {

// Where the counts of committed paths are (docs/engine.md, "Spectral transport").
constexpr const char* kCommitNote = "; the rest stay RGB (counts.spectral_paths, photons.spectral)";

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
        stats.effect("spectral", !dispersive.empty(),
                     dispersive.empty()
                         ? "render.spectral: on, but no dispersive material: every path stays RGB"
                         : "render.spectral: on: paths commit to wavelengths where they meet " +
                               std::string("\"") + dispersive + "\"" + kCommitNote);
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
                         "auto: dispersive material \"" + dispersive +
                             "\" present: paths commit to wavelengths where they meet it" +
                             kCommitNote);
        } else {
            sc.mode = ColorMode::Rgb;
            stats.effect("spectral", false, "auto: no dispersive material");
        }
        break;
    }
    return sc;
}

// What lights the scene from afar: its kind, and for a map its size, memory and the texels that
// had to be repaired (negative or not finite), so a broken HDR is visible in the stats.
void describeEnvironment(const SceneDesc& desc, const Scene& scene, RenderStats& stats) {
    const Light* env = scene.environment();
    if (!env) return;
    const LightDesc& ld = desc.lights[size_t(scene.environmentIndex())];
    const EnvironmentMap* map = env->environmentMap();
    std::string kind = ld.studio != StudioPreset::None
                           ? std::string("studio ") + toString(ld.studio)
                       : map ? "map " + ld.file
                             : std::string("constant");
    stats.set("scene", "environment", kind, "");
    if (!map) return;
    stats.set("scene", "environment_map_size",
              std::to_string(map->width()) + "x" + std::to_string(map->height()), "");
    stats.set("memory", "environment_map_bytes", int64_t(map->bytes()), "B");
    stats.set("scene", "environment_map_repaired_texels", int64_t(map->repairedTexels()), "");
    if (map->repairedTexels() > 0)
        stats.warn("environment map " + ld.file + ": " + std::to_string(map->repairedTexels()) +
                   " negative or non-finite texels emit nothing");
}

// Each gem's facets by kind (a generated cut's facet kinds, a GemCad design's tier names), so a
// render says which stone it cut: "57 facets: bezel 8, girdle 16, ...".
void describeGems(const SceneDesc& desc, RenderStats& stats) {
    for (size_t i = 0; i < desc.objects.size(); ++i) {
        const ObjectDesc& o = desc.objects[i];
        if (o.type != ObjectType::Gem || !o.mesh || o.mesh->facetKinds.empty()) continue;
        std::map<std::string, int> byKind;
        for (const std::string& k : o.mesh->facetKinds) ++byKind[k.empty() ? "(unnamed)" : k];
        std::string text = std::to_string(o.mesh->facetKinds.size()) + " facets:";
        const char* sep = " ";
        for (auto& [kind, n] : byKind) {
            text += sep + kind + " " + std::to_string(n);
            sep = ", ";
        }
        stats.set("gems", o.id.empty() ? "objects[" + std::to_string(i) + "]" : o.id, text, "");
    }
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

// Whether camera samples follow the error (render.adaptive; unset: for time_limit and
// target_error renders), and the stats' word on it.
bool decideAdaptive(const SceneDesc& d, const PassBudget& budget, RenderStats& stats) {
    const bool want = d.render.wantsAdaptive();
    if (want && budget.passes < 2) {
        stats.effect("adaptive_sampling", false, "one pass: nothing to adapt to");
        return false;
    }
    if (!want)
        stats.effect("adaptive_sampling", false,
                     d.render.adaptive ? "render.adaptive: false"
                                       : "uniform: a fixed number of passes (render.adaptive "
                                         "is on by default only with a time limit or target)");
    else
        stats.effect("adaptive_sampling", true,
                     std::string(d.render.adaptive ? "render.adaptive: true"
                                                   : "auto: a time limit or target error") +
                         "; camera samples by each pixel's error after " +
                         std::to_string(adaptiveWarmupPasses(d.render.spp)) + " uniform passes");
    return want;
}

void setAdaptiveStats(RenderStats& stats, const AdaptiveSummary& s, uint32_t warmup) {
    stats.set("adaptive", "warmup_passes", int64_t(warmup), "passes");
    stats.set("adaptive", "adaptive_passes", int64_t(s.adaptivePasses), "passes");
    stats.set("adaptive", "samples", int64_t(s.total), "samples");
    stats.set("adaptive", "min_pixel_samples", int64_t(s.minPixel), "samples");
    stats.set("adaptive", "max_pixel_samples", int64_t(s.maxPixel), "samples");
    stats.set("adaptive", "top1_share", s.top1Share, "of the samples");
    stats.set("adaptive", "converged_pixels", int64_t(s.convergedPixels), "px");
}

} // namespace

namespace {

// The scene's own stats, before anything is built.
RenderStats sceneStats(const SceneDesc& desc) {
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
    return pre;
}

// What renderLoop hands back: render()'s result, or renderPassRange()'s sums.
struct LoopOutput {
    RenderResult result;
    PassSums sums;
};

// The pass loop of render() (range null: every pass the scene asks for, its shards' sums folded
// in pass order) and renderPassRange() (passes [range->first, range->last), no time limit or
// target: the caller plans those). Both add each shard's passes from zero and merge shards in
// order, so their images are the same bits.
LoopOutput renderLoop(const SceneDesc& desc, const RenderControl& control, const PassRange* range) {
    validate(desc);
    const double t0 = nowSeconds();
    const double c0 = control.now();
    RenderStats pre = sceneStats(desc);
    SpectralContext sc = decideSpectral(desc, pre);

    // Fail early (before building) when the integrator is not in this build.
    std::unique_ptr<Integrator> integrator = makeIntegrator(desc.render.integrator);

    PassBudget budget;
    budget.passes = std::max<uint32_t>(1, desc.render.passes);
    budget.timeLimit = desc.render.timeLimit;
    budget.targetError = desc.render.targetError;
    const ShardPlan plan = shardPlan(desc);
    const uint32_t first = range ? range->first : 0;
    if (range) {
        if (range->count() == 0 || range->last > budget.passes)
            throw std::invalid_argument("renderPassRange: passes [" + std::to_string(first) + ", " +
                                        std::to_string(range->last) + ") of " +
                                        std::to_string(budget.passes));
        budget.timeLimit = budget.targetError = 0;
    }
    const uint32_t planned = budget.timeLimit > 0 || budget.targetError > 0 ? 0 : budget.passes;
    // The passes this loop renders (what the stop rule counts).
    PassBudget own = budget;
    if (range) own.passes = range->count();

    const int threads = threadsFor(desc);
    const int W = int(desc.render.width), H = int(desc.render.height);
    tbb::task_arena arena(threads);
    LoopOutput out;
    arena.execute([&] {
        if (control.onProgress)
            control.onProgress({"build", 0.0, 0.0, first + 1, planned, budget.timeLimit});
        PhaseMemory buildMemory(pre, "build");
        Scene scene(desc, sc);
        buildMemory.stop();
        pre.set("phases", "build_s", scene.buildSeconds(), "s");
        pre.set("scene", "objects", int64_t(scene.objects().size()), "");
        pre.set("scene", "triangles", int64_t(scene.triangleCount()), "");
        pre.set("scene", "facets", int64_t(scene.facetCount()), "");
        pre.set("scene", "lights", int64_t(scene.lights().size()), "");
        describeEnvironment(desc, scene, pre);
        describeGems(desc, pre);
        if (control.onLog)
            control.onLog(LogLevel::Info, "scene built: " + std::to_string(scene.triangleCount()) +
                                              " triangles, " +
                                              (sc.spectral() ? "spectral" : "RGB"));

        PassSchedule schedule(own);
        // One pass needs no sums: its image is the result (a large 1-pass render pays nothing).
        const bool single = !range && budget.passes == 1;
        // `total` holds the finished shards' sums, `shard` the passes of the one under way.
        PassAccumulator total(W, H), shard(W, H);
        size_t shardIndex = 0;
        const bool adaptive = !range && decideAdaptive(desc, budget, pre);
        if (!range)
            pre.set("shards", "split",
                    plan.openEnded ? "shards of " + std::to_string(plan.shardPasses) +
                                         " passes while the time limit lasts"
                    : plan.splittable ? std::to_string(plan.shards.size()) + " shards of up to " +
                                            std::to_string(plan.shards.front().count()) + " passes"
                                      : "no: " + plan.reason);
        if (range) pre.effect("adaptive_sampling", false, "a shard of passes: uniform");
        AdaptiveSettings as;
        as.spp = std::max<uint32_t>(1, desc.render.spp);
        as.target = budget.targetError;
        std::optional<AdaptiveSampler> sampler;
        if (adaptive) sampler.emplace(W, H, as);
        PassSamples samplePlan;
        Image singleImage;
        uint32_t done = 0;
        RenderStats stats = pre;
        RenderStats::Table convergence{"convergence", kConvergenceColumns, kConvergenceUnits, {}};
        StopReason stop = StopReason::None;
        double lastError = -1, lastOutput = nowSeconds();
        float lastScale = 1;
        // The mean so far: the finished shards and the current one's passes (a copy only when
        // both hold passes).
        auto current = [&]() -> PassAccumulator {
            if (total.passes() == 0) return shard;
            PassAccumulator all = total;
            all.merge(shard);
            return all;
        };
        for (uint32_t p = first;; ++p) {
            const double start = control.now() - c0;
            if (!schedule.startNext(start)) {
                stop = schedule.reason();
                break;
            }
            PassInfo info = passInfo(desc.render.seed, p, desc.render.photons.alpha);
            if (adaptive) {
                samplePlan = sampler->plan(p);
                if (samplePlan.total == 0) { // every pixel below the target
                    stop = StopReason::TargetError;
                    break;
                }
                info.samples = &samplePlan;
            }
            RenderControl passControl = control;
            passControl.onProgress = nullptr;
            if (control.onProgress)
                passControl.onProgress = [&, p](const RenderProgress& in) {
                    RenderProgress o = in;
                    o.pass = p + 1, o.passesPlanned = planned;
                    o.timeBudget = budget.timeLimit, o.estimatedError = lastError;
                    const double byPass = (double(p - first) + in.overall) / double(own.passes);
                    // Real time, not control.now(): progress must not move a test's fake clock.
                    const double byTime =
                        budget.timeLimit > 0 ? (nowSeconds() - t0) / budget.timeLimit : 0.0;
                    o.overall =
                        std::clamp(planned > 0 ? byPass : std::max(byPass, byTime), 0.0, 1.0);
                    if (in.phase == "done") return; // the render's own "done" comes last
                    control.onProgress(o);
                };
            RenderResult r;
            try {
                r = integrator->render(scene, desc, info, passControl);
            } catch (const RenderCanceled&) {
                if (range || !control.finishOnCancel || done == 0) throw;
                stop = StopReason::Canceled;
                break;
            }
            if (control.onPassImage && !adaptive) control.onPassImage(p, r.image);
            if (single) {
                singleImage = std::move(r.image);
            } else if (adaptive) {
                sampler->add(samplePlan, r.image);
                shard.add(r.image, &samplePlan.count);
            } else {
                shard.add(r.image);
            }
            ++done;
            foldPassStats(stats, r.stats, p == first);
            lastScale = info.radiusScale2;
            const double end = control.now() - c0;
            out.sums.passSeconds.push_back(end - start);
            // A shard is complete: its sums join the total (render() only; a range is one shard).
            if (!range && shardIndex < plan.shards.size() &&
                p + 1 == plan.shards[shardIndex].last) {
                total.merge(shard);
                shard = PassAccumulator(W, H);
                ++shardIndex;
            }
            const PassAccumulator now = range || single ? PassAccumulator(1, 1) : current();
            const PassAccumulator& sums = range ? shard : now;
            const PassError e = sums.error(), ec = sums.error("caustic");
            lastError = e.known ? e.relativeRmse : -1;
            schedule.passDone(start, end, lastError);
            convergence.rows.push_back({double(p + 1), end, end - start, e.known ? e.rmse : -1,
                                        lastError, ec.known ? ec.rmse : -1});
            if (control.onLog && e.known)
                control.onLog(LogLevel::Debug, "pass " + std::to_string(p + 1) +
                                                   ": estimated relative RMSE " +
                                                   std::to_string(e.relativeRmse));
            // Partial outputs at most once per onPassInterval (the last pass's are the result).
            if (!single && !range && control.onPass &&
                nowSeconds() - lastOutput >= control.onPassInterval) {
                RenderResult partial{sums.mean(), stats};
                if (adaptive) partial.image.aovs["samples"] = sampler->countLayer();
                partial.stats.set("passes", "passes", int64_t(sums.passes()), "passes");
                partial.stats.set("passes", "stop_reason", std::string("running"));
                partial.stats.setTable(convergence);
                completeStats(partial, t0, threads);
                control.onPass(partial);
                lastOutput = nowSeconds();
            }
            if (control.canceled() && control.finishOnCancel && !range) {
                stop = StopReason::Canceled;
                break;
            }
        }
        if (range) {
            out.sums.range = *range;
            out.sums.acc = std::move(shard);
            out.sums.stats = std::move(stats);
            out.sums.lastRadiusScale2 = lastScale;
            out.sums.threads = threads;
            out.sums.seconds = nowSeconds() - t0;
            return;
        }
        total.merge(shard); // the passes of a shard a stop rule cut short
        RenderResult& result = out.result;
        result.image = single ? std::move(singleImage) : total.mean();
        if (adaptive) {
            result.image.aovs["samples"] = sampler->countLayer();
            setAdaptiveStats(stats, sampler->summary(), adaptiveWarmupPasses(as.spp));
        }
        setPassesStats(stats, total, budget, stop, lastScale, adaptive);
        if (single) stats.set("passes", "passes", int64_t(done), "passes");
        stats.setTable(convergence);
        // Rays the vertex check cast again (Scene::retryCount); not in counts.rays.
        stats.set("counts", "vertex_retries", int64_t(scene.retryCount()), "rays");
        // Rays of the whole job (photon passes too) a stone's facet planes answered instead of
        // Embree (Scene::planeExitCount).
        stats.set("counts", "plane_exits", int64_t(scene.planeExitCount()), "rays");
        result.stats = std::move(stats);
    });
    if (range) return out;
    completeStats(out.result, t0, threads);
    if (control.onProgress) control.onProgress({"done", 1.0, 1.0});
    return out;
}

} // namespace

RenderResult render(const SceneDesc& desc, const RenderControl& control) {
    return renderLoop(desc, control, nullptr).result;
}

PassSums renderPassRange(const SceneDesc& desc, PassRange range, const RenderControl& control) {
    return std::move(renderLoop(desc, control, &range).sums);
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
            pms[i]->preparePass(scene, descs[i], control, out[i].prepare,
                                passInfo(desc.render.seed, 0));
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
                    Image img = pms[i]->renderPass(scene, descs[i], control, st, y0, y1,
                                                   passInfo(desc.render.seed, 0));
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
