// The measure table: caustic regions, energy, edge widths (radial and edge-normal), render
// statistics, LOD curves, light leak, pixel noise, corner darkening, and picks and ratios of
// those values. The image helpers came with the experiments from `gpm reproduce`.
#include "experiments/measures.h"

#include "experiments/caustic_region.h"
#include "experiments/image_metrics.h"
#include "experiments/table.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace gpm {
namespace {

Mask rectMask(int w, int h, int x0, int y0, int x1, int y1) {
    Mask m{w, h, std::vector<uint8_t>(size_t(w) * h, 0)};
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y)
        for (int x = std::max(0, x0); x < std::min(w, x1); ++x) m.inside[size_t(y) * w + x] = 1;
    return m;
}

// Median 10-90% edge width over radial lines (as radialEdgeWidth measures it) and the standard
// error of that median from the lines' spread (1.253 σ / √n, σ from the interquartile range).
std::optional<Measured> medianEdgeWidth(const Image& c, Vec2f centre, float radius) {
    const int rays = 64, samples = std::max(16, int(radius * 4));
    std::vector<double> w;
    for (int r = 0; r < rays; ++r) {
        float a = 2.0f * float(M_PI) * (float(r) + 0.5f) / float(rays);
        Vec2f outside{centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)};
        auto e =
            edgeWidth1090(sampleLine(c, outside, centre, samples), radius / double(samples - 1));
        if (e) w.push_back(*e);
    }
    if (w.size() < 4) return std::nullopt;
    std::sort(w.begin(), w.end());
    auto q = [&](double f) { return w[size_t(f * double(w.size() - 1))]; };
    return Measured{w[w.size() / 2],
                    1.253 * (q(0.75) - q(0.25)) / 1.349 / std::sqrt(double(w.size()))};
}

// 3x3 box mean (edge pixels average their in-image neighbours).
Image boxFiltered(const Image& c) {
    Image b = c;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            Vec3f sum{0, 0, 0};
            int n = 0;
            for (int yy = std::max(0, y - 1); yy <= std::min(c.height - 1, y + 1); ++yy)
                for (int xx = std::max(0, x - 1); xx <= std::min(c.width - 1, x + 1); ++xx)
                    sum = sum + c.pixels[size_t(yy) * c.width + xx], ++n;
            b.pixels[size_t(y) * c.width + x] = sum * (1.0f / float(n));
        }
    return b;
}

std::string widthText(const std::optional<Measured>& w) {
    return w ? fmtNumber(w->value, 3) + " ± " + fmtNumber(w->stdError, 2) + " px"
             : std::string("-");
}

// The caustic layer's radial edge width, raw ("raw"), on its 3x3 box mean ("box") and from the
// centroid moved 2 px either way along x and y ("moved1".."moved4"). Pixel noise moves the 10%
// and 90% crossings, and a caustic without one radial edge gives widths that depend on where
// the lines start; a comparison means something only when every variant agrees.
void radialEdge(const std::string& run, const Image& im, const Mask& region, Measurements& m) {
    Image c = aovImage(im, "caustic");
    if (c.pixels.empty() || region.count() < 4) return;
    auto ctr = centroid(c, &region);
    if (!ctr) return;
    float radius = float(2.0 * std::sqrt(double(region.count()) / M_PI)) + 4.0f;
    const std::string k = "edge_radial." + run;
    auto raw = medianEdgeWidth(c, *ctr, radius),
         box = medianEdgeWidth(boxFiltered(c), *ctr, radius);
    if (raw) m.set(k + ".raw", raw->value, raw->stdError);
    if (box) m.set(k + ".box", box->value, box->stdError);
    double lo = INFINITY, hi = -INFINITY;
    int missing = 0;
    const Vec2f moves[] = {{2, 0}, {-2, 0}, {0, 2}, {0, -2}};
    for (int i = 0; i < 4; ++i) {
        auto w = medianEdgeWidth(c, *ctr + moves[i], radius);
        if (!w) {
            ++missing;
            continue;
        }
        m.set(k + ".moved" + std::to_string(i + 1), w->value, w->stdError);
        lo = std::min(lo, w->value), hi = std::max(hi, w->value);
    }
    std::string moved =
        lo <= hi ? fmtNumber(lo, 3) + "-" + fmtNumber(hi, 3) + " px" : std::string("-");
    if (missing && lo <= hi) moved += ", " + std::to_string(missing) + " without";
    m.texts[k] =
        widthText(raw) + " (3x3 mean: " + widthText(box) + "; moved centroid: " + moved + ")";
}

// The caustic layer's edge-normal width (edgeNormalWidth) over a region, as value and text.
void normalEdge(const std::string& key, const Image& im, const Mask& region, Measurements& m) {
    Image c = aovImage(im, "caustic");
    auto e = c.pixels.empty() ? std::nullopt : edgeNormalWidth(c, &region);
    m.texts[key] = e ? fmtNumber(e->median, 3) + " ± " + fmtNumber(e->stdError, 2) + " px (" +
                           std::to_string(e->edges) + " edges)"
                     : std::string("-");
    if (e) m.set(key, e->median, e->stdError);
}

// The reference run's caustic region: "focus" (its largest part), "all", or "floor" (without the
// gems, grown 3 px).
std::optional<Mask> regionOf(const RunOutputs& runs, const MeasureSpec& s) {
    const RunOutput* ref = rendered(runs, s.reference);
    if (!ref) return std::nullopt;
    if (s.key == "floor") return floorCausticRegion(ref->result.image, ref->desc, 3);
    return causticRegion(ref->result.image, s.key == "focus");
}

template <class F> void eachRun(const MeasureSpec& s, const RunOutputs& runs, F f) {
    for (const std::string& id : s.runs)
        if (const RunOutput* r = rendered(runs, id)) f(id, *r);
}

void causticRegionMeasure(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    if (auto reg = regionOf(runs, s))
        m.set("region_px." + s.key + "." + s.reference, double(reg->count()));
}

void causticEnergy(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    auto reg = regionOf(runs, s);
    if (!reg) return;
    double ref =
        meanLuminance(aovImage(rendered(runs, s.reference)->result.image, "caustic"), &*reg);
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        m.set("caustic_energy." + id,
              meanLuminance(aovImage(r.result.image, "caustic"), &*reg) / ref);
    });
}

void edgeRadial(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    if (auto reg = regionOf(runs, s))
        eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
            radialEdge(id, r.result.image, *reg, m);
        });
}

void edgeNormal(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    auto reg = regionOf(runs, s);
    if (!reg) return;
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        normalEdge("edge_normal." + s.key + "." + id, r.result.image, *reg, m);
        Image boxed = r.result.image;
        boxed.aovs["caustic"] = boxFiltered(aovImage(r.result.image, "caustic")).pixels;
        normalEdge("edge_normal_box." + s.key + "." + id, boxed, *reg, m);
    });
}

// A render statistic "section.key", as KEY.RUN, when the render has it.
void statMeasure(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    size_t dot = s.key.find('.');
    std::string section = s.key.substr(0, dot), key = s.key.substr(dot + 1);
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        if (r.result.stats.find(section, key))
            m.set(key + "." + id, r.result.stats.number(section, key));
    });
}

// texts[reference] = the run whose KEY.RUN is nearest `target`.
void nearest(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    std::string best;
    double dist = INFINITY;
    eachRun(s, runs, [&](const std::string& id, const RunOutput&) {
        auto v = m.find(s.key + "." + id);
        if (v && std::abs(v->value - s.target) < dist)
            dist = std::abs(v->value - s.target), best = id;
    });
    if (!best.empty()) m.texts[s.reference] = best;
}

// texts["first_match"] = the run of least KEY.RUN whose caustic energy is within `target` of 1.
void firstEnergyMatch(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    std::string first;
    eachRun(s, runs, [&](const std::string& id, const RunOutput&) {
        auto e = m.find("caustic_energy." + id);
        auto v = m.find(s.key + "." + id);
        if (e && v && std::abs(e->value - 1) < s.target &&
            (first.empty() || v->value < m.find(s.key + "." + first)->value))
            first = id;
    });
    if (!first.empty()) m.texts[s.reference] = first;
}

// KEY_ratio.A = KEY.A / KEY.B for runs {A, B}.
void ratio(const MeasureSpec& s, const RunOutputs&, Measurements& m) {
    if (s.runs.size() != 2) return;
    auto a = m.find(s.key + "." + s.runs[0]), b = m.find(s.key + "." + s.runs[1]);
    if (a && b) m.set(s.key + "_ratio." + s.runs[0], a->value / b->value);
}

// The grouping's LOD curve (valid photons % against reduced vertices %, from its stats CSV).
void lodCurve(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        PlotSeries curve;
        const RenderStats::Entry* e = r.result.stats.find("grouping", "caustic_lod_csv");
        const std::string* csv = e ? std::get_if<std::string>(&e->value) : nullptr;
        if (csv) {
            std::istringstream in(*csv);
            std::string line;
            std::getline(in, line); // header
            while (std::getline(in, line)) {
                std::vector<std::string> c;
                std::stringstream ss(line);
                for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
                if (c.size() >= 3)
                    curve.x.push_back(std::stod(c[1])), curve.y.push_back(std::stod(c[2]));
            }
        }
        m.series["lod." + id] = curve;
        if (curve.x.empty()) return;
        m.set("lod_rounds." + id, double(curve.x.size()));
        m.set("lod_valid." + id, curve.y.back());
        m.set("lod_reduced." + id, curve.x.back());
        double at90 = NAN;
        for (size_t i = 0; i < curve.x.size(); ++i)
            if (curve.y[i] >= 90) {
                at90 = curve.x[i];
                break;
            }
        m.set("lod_reduced_at_90." + id, at90);
    });
}

// Two rooms: mean luminance right of the divider (x = 0 at its front edge z = 1, with a margin)
// over the left room's.
void leak(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        const Image& im = r.result.image;
        Vec2f front = projectToPixel(r.desc.camera, im.width, im.height, {0.0f, 0.0f, 1.0f});
        int x0 = int(std::ceil(front.x)) + std::max(2, im.width / 50);
        Mask right = rectMask(im.width, im.height, x0, 0, im.width, im.height);
        Mask left = rectMask(im.width, im.height, 0, 0, im.width - x0, im.height);
        m.set("leak." + id, meanLuminance(im, &right) / std::max(1e-12, meanLuminance(im, &left)));
    });
}

// Pixel residual (RMS of luminance minus its 3x3 mean) over the region, its mean luminance and
// their ratio. The residual also counts sharp detail, so it is an upper bound on noise.
void residualNoise(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    auto reg = regionOf(runs, s);
    if (!reg) return;
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        double n = boxResidualNoise(r.result.image, &*reg),
               l = meanLuminance(r.result.image, &*reg);
        m.set("noise." + id, n);
        m.set("mean_luminance." + id, l);
        m.set("noise_share." + id, n / std::max(1e-12, l));
    });
}

// Corner: mean luminance in a band along the back-floor edge over a band of back wall above it,
// ± its standard error from 8 slices of the bands along the edge (std / √8).
void cornerRatio(const MeasureSpec& s, const RunOutputs& runs, Measurements& m) {
    eachRun(s, runs, [&](const std::string& id, const RunOutput& r) {
        const Image& im = r.result.image;
        Vec2f l = projectToPixel(r.desc.camera, im.width, im.height, {-0.6f, 0.0f, -1.0f});
        Vec2f rt = projectToPixel(r.desc.camera, im.width, im.height, {0.6f, 0.0f, -1.0f});
        int band = std::max(2, im.height / 64);
        auto ratioOf = [&](int x0, int x1) {
            Mask edgeBand = rectMask(im.width, im.height, x0, int(l.y) - band, x1, int(l.y) + band);
            Mask wall =
                rectMask(im.width, im.height, x0, int(l.y) - 6 * band, x1, int(l.y) - 4 * band);
            return meanLuminance(im, &edgeBand) / std::max(1e-12, meanLuminance(im, &wall));
        };
        const int slices = 8;
        double sum = 0, sum2 = 0;
        for (int k = 0; k < slices; ++k) {
            double v = ratioOf(int(l.x + (rt.x - l.x) * float(k) / float(slices)),
                               int(l.x + (rt.x - l.x) * float(k + 1) / float(slices)));
            sum += v, sum2 += v * v;
        }
        double var = std::max(0.0, (sum2 - sum * sum / slices) / (slices - 1));
        m.set("corner_ratio." + id, ratioOf(int(l.x), int(rt.x)), std::sqrt(var / slices));
    });
}

using MeasureFn = void (*)(const MeasureSpec&, const RunOutputs&, Measurements&);
const std::vector<std::pair<std::string, MeasureFn>>& table() {
    static const std::vector<std::pair<std::string, MeasureFn>> t = {
        {"caustic_region", causticRegionMeasure},
        {"caustic_energy", causticEnergy},
        {"edge_width_radial", edgeRadial},
        {"edge_width_normal", edgeNormal},
        {"stat", statMeasure},
        {"nearest", nearest},
        {"first_energy_match", firstEnergyMatch},
        {"ratio", ratio},
        {"lod_curve", lodCurve},
        {"leak", leak},
        {"residual_noise", residualNoise},
        {"corner_ratio", cornerRatio},
    };
    return t;
}

} // namespace

const RunOutput* rendered(const RunOutputs& runs, const std::string& id) {
    auto it = runs.find(id);
    return it != runs.end() && it->second.result.ok ? &it->second : nullptr;
}

bool takeMeasure(const MeasureSpec& spec, const RunOutputs& runs, Measurements& out) {
    for (auto& [name, fn] : table())
        if (name == spec.measure) {
            fn(spec, runs, out);
            return true;
        }
    return false;
}

std::vector<std::string> measureNames() {
    std::vector<std::string> out;
    for (auto& e : table()) out.push_back(e.first);
    return out;
}

} // namespace gpm
