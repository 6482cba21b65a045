// A grade's files: grade.json, grade.md, the face-up images, the ASET map and the tilt plot.
#include "core/image_file.h"
#include "engine/output/output.h"
#include "experiments/grade.h"
#include "experiments/plot.h"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace gpm {

namespace {

nlohmann::json estimateJson(const Estimate& e) {
    return {{"value", e.value}, {"stderr", e.stdError}};
}

std::string fmt(double v, const char* f = "%.4f") {
    char b[48];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

std::string pm(const Estimate& e, const char* f = "%.4f") {
    return fmt(e.value, f) + " ± " + fmt(e.stdError, f);
}

bool has(const GradeResult& r, const std::string& m) {
    for (const std::string& x : r.measured)
        if (x == m) return true;
    return false;
}

// The ASET map as it is: each channel's share of light, 0..1 → 0..255 (gamma 1/2.2 so the weak
// green of low-angle light still reads), no tone curve that would mix the classes.
void writeAsetPng(const std::string& path, const Image& img) {
    std::vector<unsigned char> px(size_t(img.width) * size_t(img.height) * 3);
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = std::clamp(double(img.pixels[i][c]), 0.0, 1.0);
            px[i * 3 + size_t(c)] = (unsigned char)std::lround(255 * std::pow(v, 1 / 2.2));
        }
    const std::string tmp = path + ".tmp.png";
    writeRgb8File(tmp, img.width, img.height, px.data());
    std::filesystem::rename(tmp, path);
}

} // namespace

nlohmann::json GradeResult::toJson() const {
    nlohmann::json j;
    j["scene"] = scene;
    j["object"] = object;
    if (has(*this, "brightness")) j["brightness"] = estimateJson(brightness);
    if (has(*this, "fire")) {
        j["fire"] = estimateJson(fire);
        j["fire"]["flashes"] = estimateJson(flashes);
        j["fire"]["views"] = fireViews;
    }
    if (has(*this, "contrast")) {
        j["contrast"] = estimateJson(contrast);
        j["contrast"]["evenness"] = estimateJson(evenness);
        j["aset"] = {
            {"high", aset.high}, {"low", aset.low}, {"head", aset.head}, {"leak", aset.leak}};
    }
    if (has(*this, "scintillation")) j["scintillation"] = estimateJson(scintillation);
    if (has(*this, "tilt")) {
        j["tilt"] = nlohmann::json::array();
        for (const GradeTilt& t : tilt)
            j["tilt"].push_back({{"degrees", t.degrees},
                                 {"brightness", t.brightness.value},
                                 {"stderr", t.brightness.stdError}});
        j["tilt_mean"] = estimateJson(tiltMean);
    }
    const GradeView& v = options.view;
    j["settings"] = {{"brightness_light", toString(brightnessLight)},
                     {"fire_light", toString(fireLight)},
                     {"contrast_light", "aset"},
                     {"size", v.size},
                     {"distance_widths", v.distance},
                     {"head_degrees", v.headDegrees},
                     {"spp_per_pass", v.spp},
                     {"tilt_spp_per_pass", v.tiltSpp},
                     {"fire_spp_per_pass", v.fireSpp},
                     {"passes", v.passes},
                     {"max_depth", v.maxDepth},
                     {"seed", v.seed},
                     {"tilt_from", options.tiltFrom},
                     {"tilt_to", options.tiltTo},
                     {"tilt_step", options.tiltStep},
                     {"fire_chroma", options.fireChroma},
                     {"fire_over_tilt", options.fireOverTilt},
                     {"flash_level", options.flashLevel},
                     {"integrator", "pt"},
                     {"tray", "dark below the girdle plane"}};
    j["renders"] = nlohmann::json::array();
    for (const GradeRender& r : renders) {
        nlohmann::json e = {{"purpose", r.purpose},
                            {"light", toString(r.light)},
                            {"tilt_degrees", r.tiltDegrees},
                            {"spectral", r.spectral},
                            {"seconds", r.seconds}};
        for (const RenderStats::Effect& f : r.stats.effects())
            e["effects"][f.name] = {{"simulated", f.simulated}, {"reason", f.reason}};
        e["nan_samples"] = r.stats.number("counts", "nan_samples");
        j["renders"].push_back(std::move(e));
    }
    j["seconds"] = seconds;
    return j;
}

std::string GradeResult::toMarkdown() const {
    std::ostringstream o;
    o << "# Grade: " << scene << " (" << object << ")\n\n";
    o << "Face-up view at " << fmt(options.view.distance, "%g") << " widths, head "
      << fmt(options.view.headDegrees, "%g") << "°, dark tray below the girdle; "
      << options.view.passes << " passes per view of " << options.view.spp
      << " samples per pixel face-up, " << options.view.fireSpp << " for fire and "
      << options.view.tiltSpp
      << " tilted; errors are one standard error (jackknife over the "
         "passes). docs/appearance.md defines each metric.\n\n";
    o << "| metric | value | light |\n|---|---|---|\n";
    if (has(*this, "brightness"))
        o << "| brightness (vs. a white diffuser) | " << pm(brightness) << " | "
          << toString(brightnessLight) << " |\n";
    if (has(*this, "tilt"))
        o << "| brightness, mean over tilt | " << pm(tiltMean) << " | " << toString(brightnessLight)
          << " |\n";
    if (has(*this, "fire")) {
        o << "| fire (share of light in colour, mean of " << fireViews << " views) | " << pm(fire)
          << " | " << toString(fireLight) << " |\n";
        o << "| fire flashes (count per view) | " << pm(flashes, "%.1f") << " | "
          << toString(fireLight) << " |\n";
    }
    if (has(*this, "contrast")) {
        o << "| contrast (dark share) | " << pm(contrast) << " | aset |\n";
        o << "| contrast evenness | " << pm(evenness) << " | aset |\n";
    }
    if (has(*this, "scintillation"))
        o << "| scintillation (pattern change per tilt step) | " << pm(scintillation) << " | "
          << toString(fireLight) << " |\n";
    if (has(*this, "contrast"))
        o << "\nASET shares of the face-up outline: light from 45° and up "
          << fmt(aset.high, "%.3f") << ", from below 45° " << fmt(aset.low, "%.3f") << ", the head "
          << fmt(aset.head, "%.3f") << ", leaking out below the girdle " << fmt(aset.leak, "%.3f")
          << ".\n";
    if (has(*this, "tilt")) {
        o << "\n| tilt (°) | brightness |\n|---|---|\n";
        for (const GradeTilt& t : tilt)
            o << "| " << fmt(t.degrees, "%g") << " | " << pm(t.brightness) << " |\n";
    }
    o << "\n| render | light | tilt (°) | spectral | seconds |\n|---|---|---|---|---|\n";
    for (const GradeRender& r : renders)
        o << "| " << r.purpose << " | " << toString(r.light) << " | " << fmt(r.tiltDegrees, "%g")
          << " | " << (r.spectral ? "yes" : "no") << " | " << fmt(r.seconds, "%.2f") << " |\n";
    o << "\nTotal " << fmt(seconds, "%.1f")
      << " s. Every view is path traced (`pt`): the grade's view has no diffuse surface, so a "
         "photon map would have nothing to light; only the fire views of a dispersive stone are "
         "spectral.\n";
    return o.str();
}

void writeGradeOutputs(const GradeResult& r, const std::string& dir) {
    std::filesystem::create_directories(dir);
    writeTextFile(dir + "/grade.json", r.toJson().dump(2) + "\n");
    writeTextFile(dir + "/grade.md", r.toMarkdown());
    if (!r.faceUp.pixels.empty()) {
        const std::string base = dir + "/faceup_" + toString(r.brightnessLight);
        writePng(base + ".png", r.faceUp);
        writeExr(base + ".exr", r.faceUp, true, {{"gpm:grade", r.scene}});
    }
    if (!r.faceUpFire.pixels.empty() && r.fireLight != r.brightnessLight) {
        const std::string base = dir + "/faceup_" + toString(r.fireLight);
        writePng(base + ".png", r.faceUpFire);
        writeExr(base + ".exr", r.faceUpFire, true, {{"gpm:grade", r.scene}});
    }
    if (!r.asetMap.pixels.empty()) writeAsetPng(dir + "/aset.png", r.asetMap);
    if (r.tilt.size() >= 2) {
        PlotSeries s{"brightness", {}, {}}, lo{"-1 s.e.", {}, {}}, hi{"+1 s.e.", {}, {}};
        for (const GradeTilt& t : r.tilt) {
            s.x.push_back(t.degrees), s.y.push_back(t.brightness.value);
            lo.x.push_back(t.degrees), lo.y.push_back(t.brightness.value - t.brightness.stdError);
            hi.x.push_back(t.degrees), hi.y.push_back(t.brightness.value + t.brightness.stdError);
        }
        PlotOptions po;
        po.title = "Tilt performance: " + r.scene;
        po.xLabel = "tilt (degrees)";
        po.yLabel = "brightness (white diffuser = 1)";
        writePlotSvg(dir + "/tilt.svg", {s, lo, hi}, po);
        writePlotPng(dir + "/tilt.png", {s, lo, hi}, po);
    }
}

} // namespace gpm
