// Error and sharpness metrics between rendered images.
#include "experiments/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace gpm {

size_t Mask::count() const {
    size_t n = 0;
    for (auto v : inside) n += v ? 1 : 0;
    return n;
}

static void checkSameSize(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height)
        throw std::invalid_argument("images differ in size");
}

static bool selected(const Mask* mask, size_t i) {
    return !mask || mask->inside[i];
}

template <typename F>
static double meanOver(const Image& a, const Image& ref, const Mask* mask, F perChannel) {
    checkSameSize(a, ref);
    if (mask && (mask->width != a.width || mask->height != a.height))
        throw std::invalid_argument("mask differs in size from the image");
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i) {
        if (!selected(mask, i)) continue;
        for (int c = 0; c < 3; ++c) sum += perChannel(a.pixels[i][c], ref.pixels[i][c]);
        n += 3;
    }
    return n ? sum / double(n) : 0.0;
}

double rmse(const Image& a, const Image& ref, const Mask* mask) {
    return std::sqrt(meanOver(a, ref, mask, [](double x, double r) { return (x - r) * (x - r); }));
}

double clampedRmse(const Image& a, const Image& ref, const Mask* mask) {
    return std::sqrt(meanOver(a, ref, mask, [](double x, double r) {
        double d = std::clamp(x, 0.0, 1.0) - std::clamp(r, 0.0, 1.0);
        return d * d;
    }));
}

double relativeMse(const Image& a, const Image& ref, const Mask* mask, double eps) {
    return meanOver(a, ref, mask,
                    [eps](double x, double r) { return (x - r) * (x - r) / (r * r + eps); });
}

ColourError colourError(const Image& a, const Image& ref, const Mask* mask) {
    ColourError e;
    double rgb = 0, lum = 0, chroma = 0;
    Vec3d sumA(0, 0, 0), sumRef(0, 0, 0);
    size_t n = 0;
    for (size_t i = 0; i < a.pixels.size() && i < ref.pixels.size(); ++i) {
        if (!selected(mask, i)) continue;
        Vec3d d = Vec3d(a.pixels[i]) - Vec3d(ref.pixels[i]);
        double y = 0.2126 * d.x + 0.7152 * d.y + 0.0722 * d.z;
        rgb += (d.x * d.x + d.y * d.y + d.z * d.z) / 3;
        lum += y * y;
        const double g = (d.x + d.y + d.z) / 3; // the error's grey part
        chroma += ((d.x - g) * (d.x - g) + (d.y - g) * (d.y - g) + (d.z - g) * (d.z - g)) / 3;
        sumA += Vec3d(a.pixels[i]);
        sumRef += Vec3d(ref.pixels[i]);
        ++n;
    }
    if (n == 0) return e;
    e.rgb = std::sqrt(rgb / double(n));
    e.luminance = std::sqrt(lum / double(n));
    e.chroma = std::sqrt(chroma / double(n));
    for (int k = 0; k < 3; ++k) e.meanRatio[k] = sumRef[k] != 0 ? sumA[k] / sumRef[k] : 0;
    return e;
}

double meanLuminance(const Image& a, const Mask* mask) {
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (selected(mask, i)) {
            sum += luminance(a.pixels[i]);
            ++n;
        }
    return n ? sum / double(n) : 0.0;
}

Mask thresholdMask(const Image& image, double threshold) {
    Mask m{image.width, image.height, std::vector<uint8_t>(image.pixels.size())};
    for (size_t i = 0; i < image.pixels.size(); ++i)
        m.inside[i] = luminance(image.pixels[i]) > threshold;
    return m;
}

Mask differenceMask(const Image& with, const Image& without, double threshold) {
    checkSameSize(with, without);
    Mask m{with.width, with.height, std::vector<uint8_t>(with.pixels.size())};
    for (size_t i = 0; i < with.pixels.size(); ++i)
        m.inside[i] =
            std::abs(luminance(with.pixels[i]) - luminance(without.pixels[i])) > threshold;
    return m;
}

static double bilinearLuminance(const Image& im, float x, float y) {
    // Pixel centres sit at integer + 0.5.
    float fx = std::clamp(x - 0.5f, 0.0f, float(im.width - 1));
    float fy = std::clamp(y - 0.5f, 0.0f, float(im.height - 1));
    int x0 = int(fx), y0 = int(fy);
    int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
    float tx = fx - x0, ty = fy - y0;
    double a = luminance(im.at(x0, y0)), b = luminance(im.at(x1, y0));
    double c = luminance(im.at(x0, y1)), d = luminance(im.at(x1, y1));
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

std::vector<double> sampleLine(const Image& image, Vec2f p0, Vec2f p1, int samples) {
    std::vector<double> out;
    if (samples < 2 || image.width == 0 || image.height == 0) return out;
    out.reserve(samples);
    for (int i = 0; i < samples; ++i) {
        float t = float(i) / float(samples - 1);
        Vec2f p = p0 + (p1 - p0) * t;
        out.push_back(bilinearLuminance(image, p.x, p.y));
    }
    return out;
}

std::optional<double> edgeWidth1090(const std::vector<double>& profile, double spacing, int plateau,
                                    double minContrast) {
    int n = int(profile.size());
    if (n < 2 * plateau + 2 || plateau < 1) return std::nullopt;
    double lo = 0, hi = 0;
    for (int i = 0; i < plateau; ++i) {
        lo += profile[i];
        hi += profile[n - 1 - i];
    }
    lo /= plateau;
    hi /= plateau;
    if (hi - lo < minContrast) return std::nullopt;
    auto crossing = [&](double level) -> std::optional<double> {
        for (int i = 1; i < n; ++i)
            if (profile[i - 1] < level && profile[i] >= level) {
                double f = (level - profile[i - 1]) / (profile[i] - profile[i - 1]);
                return (i - 1 + f) * spacing;
            }
        return std::nullopt;
    };
    auto a = crossing(lo + 0.1 * (hi - lo));
    auto b = crossing(lo + 0.9 * (hi - lo));
    if (!a || !b || *b < *a) return std::nullopt;
    return *b - *a;
}

std::optional<double> radialEdgeWidth(const Image& image, Vec2f centre, float radius, int rays) {
    std::vector<double> widths;
    int samples = std::max(16, int(radius * 4));
    double spacing = radius / double(samples - 1);
    for (int r = 0; r < rays; ++r) {
        float a = 2.0f * kPi * (float(r) + 0.5f) / float(rays);
        Vec2f outside{centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)};
        auto w = edgeWidth1090(sampleLine(image, outside, centre, samples), spacing);
        if (w) widths.push_back(*w);
    }
    if (widths.empty()) return std::nullopt;
    std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
    return widths[widths.size() / 2];
}

namespace {

// Luminance plane with bilinear sampling at pixel coordinates (centres at integer + 0.5).
struct LumaPlane {
    int w = 0, h = 0;
    std::vector<float> v;
    float at(int x, int y) const { return v[size_t(y) * w + x]; }
    float sample(float x, float y) const {
        float fx = std::clamp(x - 0.5f, 0.0f, float(w - 1));
        float fy = std::clamp(y - 0.5f, 0.0f, float(h - 1));
        int x0 = int(fx), y0 = int(fy);
        int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
        float tx = fx - float(x0), ty = fy - float(y0);
        return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) +
               (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
    }
};

double quantileOf(std::vector<double> v, double f) {
    if (v.empty()) return 0;
    size_t k = std::min(v.size() - 1, size_t(f * double(v.size() - 1)));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
}

// Walks from index c of `p` in direction `dir` (+1 or -1) while the profile keeps rising (sign
// +1) or falling (sign -1), within `tol` of its running extreme; returns the extreme's index.
int walkToPlateau(const std::vector<double>& p, int c, int dir, int sign, double relTol,
                  double absTol) {
    int best = c;
    for (int i = c + dir; i >= 0 && i < int(p.size()); i += dir) {
        double rise = sign * (p[i] - p[c]), bestRise = sign * (p[best] - p[c]);
        if (rise > bestRise)
            best = i;
        else if (bestRise - rise > std::max(relTol * bestRise, absTol))
            break;
    }
    return best;
}

// Position (in samples) where `p` crosses `level` nearest c, searching from c toward `dir`
// (the side where the level lies) up to index `end`.
std::optional<double> crossingFrom(const std::vector<double>& p, int c, int end, int dir,
                                   double level) {
    for (int i = c; i != end; i += dir) {
        double a = p[i], b = p[i + dir];
        if ((a - level) * (b - level) <= 0 && a != b) return i + dir * (level - a) / (b - a);
        if (a == level) return double(i);
    }
    return std::nullopt;
}

} // namespace

std::optional<EdgeNormalWidth> edgeNormalWidth(const Image& image, const Mask* region,
                                               const EdgeNormalOptions& o) {
    const int w = image.width, h = image.height;
    if (w < 3 || h < 3) return std::nullopt;
    if (region && (region->width != w || region->height != h))
        throw std::invalid_argument("mask differs in size from the image");
    LumaPlane L{w, h, std::vector<float>(size_t(w) * h)};
    for (size_t i = 0; i < L.v.size(); ++i) L.v[i] = luminance(image.pixels[i]);

    std::vector<float> gx(L.v.size(), 0.0f), gy(L.v.size(), 0.0f);
    std::vector<double> mags, lums, residuals;
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            size_t i = size_t(y) * w + x;
            // Sobel, divided by 8 so a unit-slope ramp gives 1 per pixel.
            gx[i] = (L.at(x + 1, y - 1) + 2 * L.at(x + 1, y) + L.at(x + 1, y + 1) -
                     L.at(x - 1, y - 1) - 2 * L.at(x - 1, y) - L.at(x - 1, y + 1)) /
                    8.0f;
            gy[i] = (L.at(x - 1, y + 1) + 2 * L.at(x, y + 1) + L.at(x + 1, y + 1) -
                     L.at(x - 1, y - 1) - 2 * L.at(x, y - 1) - L.at(x + 1, y - 1)) /
                    8.0f;
            // Gradients everywhere (non-maximum suppression looks past the region's rim);
            // statistics over the region only.
            if (!selected(region, i)) continue;
            mags.push_back(std::hypot(gx[i], gy[i]));
            lums.push_back(L.at(x, y));
            double box = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) box += L.at(x + dx, y + dy);
            residuals.push_back(std::abs(L.at(x, y) - box / 9.0));
        }
    if (mags.empty()) return std::nullopt;
    const double maxMag = *std::max_element(mags.begin(), mags.end());
    if (!(maxMag > 0)) return std::nullopt;
    // Either test admits a pixel: the top fraction alone would admit only part of many equally
    // strong edges once they fill more than that fraction of the region.
    const double gate = std::min(quantileOf(mags, 1.0 - o.topFraction), 0.5 * maxMag);
    const double contrastFloor = o.minContrast * quantileOf(lums, 0.99);
    // Robust noise σ of L from the median |L - box mean| (σ·√(8/9) per pixel, 0.6745 of it the
    // median of its absolute value), so plateau noise does not end a walk early.
    const double noise = quantileOf(residuals, 0.5) / 0.6745 / std::sqrt(8.0 / 9.0);

    struct Cand {
        double mag;
        int x, y;
    };
    std::vector<Cand> cands;
    for (int y = 1; y + 1 < h; ++y)
        for (int x = 1; x + 1 < w; ++x) {
            size_t i = size_t(y) * w + x;
            if (!selected(region, i)) continue;
            double m = std::hypot(gx[i], gy[i]);
            if (m < gate || m <= 0) continue;
            float ux = float(gx[i] / m), uy = float(gy[i] / m);
            auto magAt = [&](float px, float py) {
                // Gradient magnitude at a sub-pixel point, bilinear over the 4 nearest pixels.
                float fx = std::clamp(px - 0.5f, 1.0f, float(w - 2));
                float fy = std::clamp(py - 0.5f, 1.0f, float(h - 2));
                int x0 = std::min(int(fx), w - 3), y0 = std::min(int(fy), h - 3);
                float tx = fx - x0, ty = fy - y0;
                auto g = [&](int xx, int yy) {
                    size_t j = size_t(yy) * w + xx;
                    return std::hypot(gx[j], gy[j]);
                };
                return (g(x0, y0) * (1 - tx) + g(x0 + 1, y0) * tx) * (1 - ty) +
                       (g(x0, y0 + 1) * (1 - tx) + g(x0 + 1, y0 + 1) * tx) * ty;
            };
            float cx = x + 0.5f, cy = y + 0.5f;
            if (m < magAt(cx + ux, cy + uy) || m < magAt(cx - ux, cy - uy)) continue;
            cands.push_back({m, x, y});
        }
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
        return a.mag != b.mag ? a.mag > b.mag : a.y != b.y ? a.y < b.y : a.x < b.x;
    });

    // Spacing: a coarse occupancy grid of cells minSeparation wide, checked 3x3 around each.
    const float sep = std::max(o.minSeparation, 1e-3f);
    const int gw = int(std::ceil(w / sep)) + 1, gh = int(std::ceil(h / sep)) + 1;
    std::vector<std::vector<Vec2f>> taken(size_t(gw) * gh);
    const int half = std::max(2, int(std::ceil(o.maxLength / o.step)));
    std::vector<double> widths, p(size_t(2 * half + 1));
    for (const Cand& c : cands) {
        float cx = c.x + 0.5f, cy = c.y + 0.5f;
        int gxc = int(cx / sep), gyc = int(cy / sep);
        bool near = false;
        for (int dy = -1; dy <= 1 && !near; ++dy)
            for (int dx = -1; dx <= 1 && !near; ++dx) {
                int X = gxc + dx, Y = gyc + dy;
                if (X < 0 || Y < 0 || X >= gw || Y >= gh) continue;
                for (Vec2f q : taken[size_t(Y) * gw + X])
                    if (std::hypot(q.x - cx, q.y - cy) < sep) near = true;
            }
        if (near) continue;
        size_t i = size_t(c.y) * w + c.x;
        float ux = float(gx[i] / c.mag), uy = float(gy[i] / c.mag);
        for (int k = -half; k <= half; ++k)
            p[k + half] = L.sample(cx + ux * o.step * k, cy + uy * o.step * k);
        int ci = half;
        int top = walkToPlateau(p, ci, +1, +1, o.riseTolerance, 3 * noise);
        int bottom = walkToPlateau(p, ci, -1, -1, o.riseTolerance, 3 * noise);
        double lo = p[ci], hi = p[ci];
        for (int k = bottom; k <= top; ++k) lo = std::min(lo, p[k]), hi = std::max(hi, p[k]);
        // On a noisy plateau the extreme is a noise peak: take the plateau's level as the mean
        // of the span's samples within 3 noise σ of it (the extreme itself when noise-free).
        double hiSum = 0, loSum = 0;
        int hiN = 0, loN = 0;
        for (int k = bottom; k <= top; ++k) {
            if (p[k] >= hi - 3 * noise) hiSum += p[k], ++hiN;
            if (p[k] <= lo + 3 * noise) loSum += p[k], ++loN;
        }
        hi = hiSum / hiN, lo = loSum / loN;
        if (hi - lo < std::max(contrastFloor, o.minNoiseContrast * noise) || hi - lo <= 0) continue;
        auto cross = [&](double level) {
            return level >= p[ci] ? crossingFrom(p, ci, top, +1, level)
                                  : crossingFrom(p, ci, bottom, -1, level);
        };
        auto a = cross(lo + 0.1 * (hi - lo)), b = cross(lo + 0.9 * (hi - lo));
        if (!a || !b) continue;
        // A step, not a spike or a thin line: beyond each crossing, away from the edge, the
        // profile keeps to its side (mean over minPlateau px above 75% / below 25%).
        const int plateau = std::max(1, int(std::lround(o.minPlateau / o.step)));
        auto meanOverRange = [&](double from, int dir) {
            double sum = 0;
            int n = 0;
            for (int k = 1; k <= plateau; ++k) {
                int j = int(dir > 0 ? std::ceil(from) : std::floor(from)) + dir * (k - 1);
                if (j < 0 || j >= int(p.size())) break;
                sum += p[j], ++n;
            }
            return n ? sum / n : NAN;
        };
        double above = meanOverRange(std::max(*a, *b), +1),
               below = meanOverRange(std::min(*a, *b), -1);
        if (!(above >= lo + 0.75 * (hi - lo)) || !(below <= lo + 0.25 * (hi - lo))) continue;
        widths.push_back(std::abs(*b - *a) * o.step);
        taken[size_t(gyc) * gw + gxc].push_back({cx, cy});
    }
    if (widths.size() < 3) return std::nullopt;

    auto median = [](std::vector<double> v) {
        size_t k = v.size() / 2;
        std::nth_element(v.begin(), v.begin() + k, v.end());
        double m = v[k];
        if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + k));
        return m;
    };
    EdgeNormalWidth out;
    out.median = median(widths);
    out.edges = widths.size();
    std::mt19937_64 rng(o.seed);
    std::uniform_int_distribution<size_t> pick(0, widths.size() - 1);
    std::vector<double> resample(widths.size());
    double sum = 0, sum2 = 0;
    for (int b = 0; b < o.bootstrap; ++b) {
        for (double& r : resample) r = widths[pick(rng)];
        double m = median(resample);
        sum += m, sum2 += m * m;
    }
    if (o.bootstrap > 1)
        out.stdError =
            std::sqrt(std::max(0.0, (sum2 - sum * sum / o.bootstrap) / (o.bootstrap - 1)));
    return out;
}

std::optional<Vec2f> centroid(const Image& image, const Mask* mask) {
    double sx = 0, sy = 0, sw = 0;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            size_t i = size_t(y) * image.width + x;
            if (!selected(mask, i)) continue;
            double w = std::max(0.0f, luminance(image.pixels[i]));
            sx += w * (x + 0.5);
            sy += w * (y + 0.5);
            sw += w;
        }
    if (sw <= 0) return std::nullopt;
    return Vec2f(float(sx / sw), float(sy / sw));
}

} // namespace gpm

namespace gpm {

double boxResidualNoise(const Image& im, const Mask* mask) {
    double sum = 0;
    size_t n = 0;
    for (int y = 1; y + 1 < im.height; ++y)
        for (int x = 1; x + 1 < im.width; ++x) {
            if (mask && !mask->inside[size_t(y) * im.width + x]) continue;
            double box = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) box += luminance(im.at(x + dx, y + dy));
            double r = luminance(im.at(x, y)) - box / 9.0;
            sum += r * r;
            ++n;
        }
    return n ? std::sqrt(sum / double(n)) : 0.0;
}

Image aovImage(const Image& image, const std::string& layer) {
    auto it = image.aovs.find(layer);
    if (it == image.aovs.end()) return {};
    Image out(image.width, image.height);
    out.pixels = it->second;
    return out;
}

} // namespace gpm
