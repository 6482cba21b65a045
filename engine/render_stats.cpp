// The statistics a render reports beyond its passes' own (render() and mergePassSums()).
#include "engine/render_stats.h"

#include "core/image.h"

#include <cmath>
#include <variant>

namespace gpm {

bool summedOverPasses(const RenderStats::Entry& e) {
    if (e.section == "phases") return true;
    return e.section == "counts" &&
           (e.key == "samples" || e.key == "rays" || e.key == "nan_samples" ||
            e.key == "spectral_paths" || e.key == "dispersion_replays");
}

void foldPassStats(RenderStats& into, const RenderStats& pass, bool first) {
    for (auto& e : pass.entries()) {
        const double* v = std::get_if<double>(&e.value);
        const int64_t* i = std::get_if<int64_t>(&e.value);
        if (!first && summedOverPasses(e) && (v || i))
            into.add(e.section, e.key, v ? *v : double(*i), e.unit);
        else
            into.set(e.section, e.key, e.value, e.unit);
    }
    if (first) {
        for (auto& e : pass.effects()) into.effect(e.name, e.simulated, e.reason);
        for (auto& w : pass.warnings()) into.warn(w);
    }
}

namespace {

// No NaN/Inf pixel leaves the engine: the last line of defence (integrators drop bad samples
// already; a non-zero count here is a bug worth seeing in the stats).
int64_t scrubImage(Image& image) {
    int64_t bad = 0;
    auto scrub = [&](std::vector<Vec3f>& px) {
        for (auto& p : px)
            if (!isFinite(p)) {
                p = Vec3f(0, 0, 0);
                ++bad;
            }
    };
    scrub(image.pixels);
    for (auto& [name, layer] : image.aovs) scrub(layer);
    return bad;
}

} // namespace

void completeStats(RenderResult& r, double t0, int threads) {
    RenderStats& stats = r.stats;
    stats.set("image", "nan_inf_pixels", scrubImage(r.image), "px");
    stats.set("image", "nan_samples", int64_t(stats.number("counts", "nan_samples")), "samples");
    const double renderS = stats.number("phases", "render_s");
    if (renderS > 0)
        stats.set("counts", "rays_per_s", stats.number("counts", "rays") / renderS, "rays/s");
    stats.set("phases", "total_s", nowSeconds() - t0, "s");
    stats.set("memory", "peak_rss", peakRssBytes(), "B");
    stats.set("counts", "threads", int64_t(threads), "");
}

const std::vector<std::string> kConvergenceColumns = {
    "pass", "elapsed", "pass_time", "est_rmse", "est_relative_rmse", "est_rmse_caustic"};
const std::vector<std::string> kConvergenceUnits = {"", "s", "s", "", "", ""};

void setPassesStats(RenderStats& stats, const PassAccumulator& acc, const PassBudget& budget,
                    StopReason stop, float lastRadiusScale2, bool adaptive) {
    const PassError e = acc.error(), ec = acc.error("caustic");
    stats.set("passes", "passes", int64_t(acc.passes()), "passes");
    stats.set("passes", "passes_planned", int64_t(budget.passes), "passes");
    stats.set("passes", "time_limit", double(budget.timeLimit), "s");
    stats.set("passes", "target_error", double(budget.targetError), "");
    stats.set("passes", "stop_reason", std::string(toString(stop)));
    stats.set("passes", "radius_scale_last", std::sqrt(double(lastRadiusScale2)), "");
    if (!e.known) return;
    stats.set("passes", "est_rmse", e.rmse, "");
    stats.set("passes", "est_relative_rmse", e.relativeRmse, "");
    if (ec.known) stats.set("passes", "est_rmse_caustic", ec.rmse, "");
    stats.set("passes", "est_note",
              std::string(adaptive ? "noise only: each pixel's passes as batches of its "
                                     "samples (weighted); photon bias not included"
                                   : "noise only: pixel variance across passes / "
                                     "passes; photon bias not included"));
}

} // namespace gpm
