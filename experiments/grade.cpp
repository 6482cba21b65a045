#include "experiments/grade.h"

#include "engine/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

namespace gpm {

namespace {

// One view, rendered pass by pass: the engine hands over each pass's own image.
struct RenderedView {
    ViewRequest request;
    SceneDesc scene;
    StoneMask mask;
    double diffuser = 0; // white diffuser luminance in this view's light
    PassImages passes;
    GradeRender info;
};

PassImages renderPasses(const SceneDesc& scene, RenderStats& stats,
                        const std::atomic<bool>* cancel) {
    PassImages out;
    RenderControl control;
    control.cancel = cancel;
    control.onPassImage = [&](uint32_t, const Image& pass) { out.add(pass); };
    RenderResult result = render(scene, control);
    if (out.count() != scene.render.passes)
        throw std::runtime_error("grade: the render reported " + std::to_string(out.count()) +
                                 " of " + std::to_string(scene.render.passes) + " passes");
    stats = std::move(result.stats);
    return out;
}

std::string purposeOf(bool brightness, bool fire, bool aset) {
    if (aset) return "contrast (ASET)";
    std::string s;
    if (brightness) s = "brightness, tilt";
    if (fire) s += std::string(s.empty() ? "" : ", ") + "fire, scintillation";
    return s;
}

} // namespace

std::vector<double> tiltAngles(double from, double to, double step) {
    if (!(step > 0) || !(to >= from) || !std::isfinite(from) || !std::isfinite(to))
        throw std::invalid_argument("tilt sweep: need from <= to and a step > 0");
    if (from < -45 || to > 45) throw std::invalid_argument("tilt sweep: at most ±45 degrees");
    std::vector<double> t;
    const int n = int(std::floor((to - from) / step + 1e-9));
    if (n > 60) throw std::invalid_argument("tilt sweep: at most 61 angles");
    for (int i = 0; i <= n; ++i) t.push_back(from + step * i);
    bool hasZero = false;
    for (double a : t) hasZero = hasZero || std::abs(a) < 1e-9;
    if (!hasZero && from < 0 && to > 0) {
        t.push_back(0);
        std::sort(t.begin(), t.end());
    }
    for (double& a : t)
        if (std::abs(a) < 1e-9) a = 0;
    return t;
}

GradeResult gradeStone(const GradedStone& stone, const GradeOptions& o,
                       const GradeProgress& progress) {
    const auto start = std::chrono::steady_clock::now();
    GradeResult res;
    res.scene = stone.name;
    res.object = stone.id;
    res.options = o;
    res.brightnessLight = o.light.value_or(StudioPreset::Lightbox);
    res.fireLight = o.light.value_or(StudioPreset::Spots);
    if (o.light == StudioPreset::Aset)
        throw std::invalid_argument("--light: aset is not a light to grade in");
    const bool dispersive = stone.material.ior.dispersive();

    // The views each metric needs: brightness over the tilts, the spots (spectral for a
    // dispersive stone) over the tilts for scintillation or face-up for fire, the ASET map.
    // Scintillation needs the sweep too, even when the tilt metric is not wanted.
    const std::vector<double> tilts = o.wantTilt || o.wantScintillation
                                          ? tiltAngles(o.tiltFrom, o.tiltTo, o.tiltStep)
                                          : std::vector<double>{0};
    std::vector<RenderedView> views;
    auto want = [&](StudioPreset light, double tilt, bool spectral, bool b, bool f, bool a) {
        RenderedView v;
        v.request = {light, tilt, spectral, f && o.wantFire ? o.view.fireSpp : 0};
        v.info.purpose = purposeOf(b, f, a);
        views.push_back(std::move(v));
    };
    std::vector<size_t> brightnessViews, fireViews;
    size_t asetView = size_t(-1);
    if (o.wantBrightness || o.wantTilt)
        for (double t : (o.wantTilt ? tilts : std::vector<double>{0})) {
            brightnessViews.push_back(views.size());
            want(res.brightnessLight, t, false, true, false, false);
        }
    if (o.wantFire || o.wantScintillation) {
        const bool sweep = o.wantScintillation || (o.wantFire && o.fireOverTilt);
        const std::vector<double> ft =
            sweep ? tiltAngles(o.tiltFrom, o.tiltTo, o.tiltStep) : std::vector<double>{0};
        for (double t : ft) {
            fireViews.push_back(views.size());
            want(res.fireLight, t, dispersive, false, true, false);
        }
    }
    if (o.wantContrast) {
        asetView = views.size();
        want(StudioPreset::Aset, 0, false, false, false, true);
    }

    for (size_t i = 0; i < views.size(); ++i) {
        RenderedView& v = views[i];
        v.scene = gradeScene(stone, v.request, o.view);
        v.mask = stoneMaskOf(v.scene);
        if (v.request.light != StudioPreset::Aset)
            v.diffuser = diffuserLuminanceOf(v.scene, v.request.tiltDegrees);
        const auto t0 = std::chrono::steady_clock::now();
        v.passes = renderPasses(v.scene, v.info.stats, o.cancel);
        v.info.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        v.info.light = v.request.light;
        v.info.tiltDegrees = v.request.tiltDegrees;
        v.info.spectral = v.request.spectral;
        if (progress) progress(v.info, i + 1, views.size());
    }
    const size_t n = o.view.passes;

    auto faceUpOf = [&](const std::vector<size_t>& list) -> const RenderedView* {
        for (size_t i : list)
            if (views[i].request.tiltDegrees == 0) return &views[i];
        return nullptr;
    };
    const RenderedView* faceUp = faceUpOf(brightnessViews);
    const RenderedView* faceUpSpots = faceUpOf(fireViews);
    if (faceUp) res.faceUp = faceUp->passes.mean();
    if (faceUpSpots) res.faceUpFire = faceUpSpots->passes.mean();

    // Every metric of every view at each left-out pass (index k + 1, 0 = all passes), each mean
    // image made once; the jackknives below read these tables.
    std::vector<std::vector<double>> bright(views.size()), dark(views.size()), even(views.size());
    std::vector<std::vector<FireMeasure>> fire(views.size());
    std::vector<double> scint(n + 1, 0);
    std::vector<std::vector<float>> noise(views.size()), noiseLeftOut(views.size());
    if (o.wantFire)
        for (size_t i : fireViews) {
            // One noise estimate per view from all its passes (re-estimating it per left-out
            // pass adds its own scatter to the jackknife); a mean of n − 1 passes has n/(n − 1)
            // its variance.
            noise[i] = chromaVarianceOf(views[i].passes);
            noiseLeftOut[i] = noise[i];
            for (float& x : noiseLeftOut[i]) x *= float(n) / float(std::max<size_t>(1, n - 1));
        }
    const bool scintillation = o.wantScintillation && fireViews.size() >= 2;
    // Bright for scintillation: the flash level over the face-up spots view's diffuser.
    const double scintLevel =
        scintillation ? o.flashLevel * (faceUpSpots ? faceUpSpots : &views[fireViews[0]])->diffuser
                      : 0;
    std::vector<Image> fireMeans(fireViews.size());
    for (int k = -1; k < int(n); ++k) {
        for (size_t i : brightnessViews)
            bright[i].push_back(
                brightnessOf(views[i].passes.mean(k), views[i].mask, views[i].diffuser));
        for (size_t j = 0; j < fireViews.size(); ++j) {
            const RenderedView& v = views[fireViews[j]];
            fireMeans[j] = v.passes.mean(k);
            if (o.wantFire) {
                const FireOptions fo{o.fireChroma, o.flashLevel * v.diffuser};
                const std::vector<float>& nz =
                    k < 0 ? noise[fireViews[j]] : noiseLeftOut[fireViews[j]];
                fire[fireViews[j]].push_back(fireOf(fireMeans[j], v.mask, fo, &nz));
            }
        }
        if (scintillation) {
            std::vector<const Image*> ptrs;
            std::vector<const StoneMask*> masks;
            for (size_t j = 0; j < fireViews.size(); ++j) {
                ptrs.push_back(&fireMeans[j]);
                masks.push_back(&views[fireViews[j]].mask);
            }
            scint[size_t(k + 1)] = scintillationOf(ptrs, masks, scintLevel);
        }
        if (asetView != size_t(-1)) {
            const ContrastMeasure c =
                contrastOf(views[asetView].passes.mean(k), views[asetView].mask);
            dark[asetView].push_back(c.darkShare);
            even[asetView].push_back(c.evenness);
        }
    }
    auto fromTable = [&](const std::vector<double>& t) {
        return jackknife(n, [&](int k) { return t[size_t(k + 1)]; });
    };

    if (faceUp && o.wantBrightness) {
        res.brightness = fromTable(bright[size_t(faceUp - views.data())]);
        res.measured.push_back("brightness");
    }
    if (o.wantTilt) {
        std::vector<double> mean(n + 1, 0);
        for (size_t i : brightnessViews) {
            res.tilt.push_back({views[i].request.tiltDegrees, fromTable(bright[i])});
            for (size_t k = 0; k <= n; ++k)
                mean[k] += bright[i][k] / double(brightnessViews.size());
        }
        res.tiltMean = fromTable(mean);
        res.measured.push_back("tilt");
    }
    if (o.wantFire && !fireViews.empty()) {
        // The mean over the views of each view's measure.
        std::vector<double> share(n + 1, 0), flashes(n + 1, 0);
        for (size_t i : fireViews)
            for (size_t k = 0; k <= n; ++k) {
                share[k] += fire[i][k].share / double(fireViews.size());
                flashes[k] += fire[i][k].flashes / double(fireViews.size());
            }
        res.fire = fromTable(share);
        res.flashes = fromTable(flashes);
        res.fireViews = fireViews.size();
        res.measured.push_back("fire");
    }
    if (scintillation) {
        res.scintillation = fromTable(scint);
        res.measured.push_back("scintillation");
    }
    if (asetView != size_t(-1)) {
        const RenderedView& v = views[asetView];
        res.asetMap = v.passes.mean();
        res.aset = asetSharesOf(res.asetMap, v.mask);
        res.contrast = fromTable(dark[asetView]);
        res.evenness = fromTable(even[asetView]);
        res.measured.push_back("contrast");
    }
    for (RenderedView& v : views) res.renders.push_back(std::move(v.info));
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return res;
}

} // namespace gpm
