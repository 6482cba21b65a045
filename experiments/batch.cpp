// Batch rendering with resume: skip, or render + write + hash.
#include "experiments/batch.h"

#include "engine/output/output.h"
#include "engine/render.h"
#include "experiments/run_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>

namespace gpm {

void applyScale(SceneDesc& s, double f) {
    if (!(f > 0) || f == 1.0) return;
    auto px = [f](uint32_t v) { return uint32_t(std::max(8.0, std::round(v * f))); };
    s.render.width = px(s.render.width);
    s.render.height = px(s.render.height);
    auto ph = [f](uint64_t v) {
        return v == 0 ? 0 : uint64_t(std::max(200.0, std::round(double(v) * f * f)));
    };
    s.render.photons.caustic = ph(s.render.photons.caustic);
    s.render.photons.global = ph(s.render.photons.global);
}

BatchResult renderBatchItem(const BatchItem& item,
                            const std::function<void(const std::string&)>& log) {
    namespace fs = std::filesystem;
    BatchResult out;
    const std::string hash = sceneHash(item.scene);
    const int w = int(item.scene.render.width), h = int(item.scene.render.height);
    std::string why;
    if (item.resume && outputsComplete(item.dir, item.name, hash, w, h, &why, &out.stats)) {
        try {
            out.image = readExr((fs::path(item.dir) / (item.name + ".exr")).string());
            out.ok = out.skipped = true;
            out.wallSeconds = out.stats.number("phases", "total_s");
            return out;
        } catch (const std::exception&) {
            // fall through and render again
        }
    }
    if (log && item.resume && fs::exists(fs::path(item.dir) / (item.name + ".stats.json")))
        log("re-rendering: " + why);
    std::error_code ec;
    fs::create_directories(item.dir, ec);
    std::mutex m;
    std::string lastPhase;
    int lastQuarter = -1;
    RenderControl control;
    control.cancel = item.cancel;
    control.onProgress = [&](const RenderProgress& p) {
        if (!log) return;
        std::lock_guard<std::mutex> lk(m);
        int quarter = int(p.fraction * 4);
        if (p.phase != lastPhase || (p.phase == "render" && quarter > lastQuarter)) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s %.0f%% (overall %.0f%%)", p.phase.c_str(),
                          p.fraction * 100, p.overall * 100);
            log(buf);
            lastPhase = p.phase;
            lastQuarter = quarter;
        }
    };
    control.onLog = [&](LogLevel level, const std::string& msg) {
        if (log && level >= LogLevel::Warn)
            log((level == LogLevel::Warn ? "warning: " : "error: ") + msg);
    };
    double t0 = nowSeconds();
    try {
        RenderResult r = render(item.scene, control);
        out.wallSeconds = nowSeconds() - t0;
        r.stats.set(kSceneHashSection, kSceneHashKey, hash);
        OutputOptions opt;
        opt.floatExr = true;
        writeOutputs(r, item.scene, item.dir, item.name, opt);
        out.stats = r.stats;
        out.image = std::move(r.image);
        out.ok = true;
    } catch (const RenderCanceled&) {
        out.error = "canceled";
    } catch (const std::exception& e) {
        out.error = e.what();
    }
    return out;
}

} // namespace gpm
