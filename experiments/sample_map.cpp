#include "experiments/sample_map.h"

#include "core/image_file.h"
#include "experiments/contact_sheet.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace gpm {

namespace {

// Stops of the ramp: near black, violet, red, orange, pale yellow (brightness rises throughout,
// so the map reads in grey too).
constexpr std::array<std::array<double, 3>, 5> kStops = {
    {{12, 8, 36}, {96, 28, 128}, {200, 52, 64}, {244, 140, 32}, {252, 240, 150}}};

constexpr int kBarWidth = 70; // the legend at the right: a bar and its labels

std::string countLabel(double c) {
    char s[32];
    if (c >= 10000)
        std::snprintf(s, sizeof s, "%.0fk", c / 1000);
    else
        std::snprintf(s, sizeof s, "%.0f", c);
    return s;
}

} // namespace

void sampleMapColour(double t, unsigned char rgb[3]) {
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * double(kStops.size() - 1);
    const size_t i = std::min(size_t(t), kStops.size() - 2);
    const double f = t - double(i);
    for (int c = 0; c < 3; ++c)
        rgb[c] = (unsigned char)std::lround(kStops[i][size_t(c)] * (1 - f) +
                                            kStops[i + 1][size_t(c)] * f);
}

bool writeSampleMap(const Image& image, const std::string& dir, const std::string& name) {
    auto it = image.aovs.find("samples");
    if (it == image.aovs.end() || image.width <= 0 || image.height <= 0) return false;
    const std::vector<Vec3f>& counts = it->second;
    double lo = INFINITY, hi = 0;
    for (const Vec3f& c : counts) {
        if (!(c.x > 0)) continue;
        lo = std::min(lo, double(c.x));
        hi = std::max(hi, double(c.x));
    }
    if (!(hi > 0)) lo = hi = 1;
    const double span = hi > lo ? std::log(hi / lo) : 1.0;
    auto position = [&](double c) { return c > 0 ? std::log(c / lo) / span : 0.0; };

    const int W = image.width + kBarWidth, H = std::max(image.height, 64);
    std::vector<unsigned char> px(size_t(W) * size_t(H) * 3, 255);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            sampleMapColour(position(counts[size_t(y) * size_t(image.width) + size_t(x)].x),
                            &px[(size_t(y) * size_t(W) + size_t(x)) * 3]);
    // The bar: most samples at the top.
    const int barX = image.width + 8, barTop = 10, barBottom = H - 10;
    for (int y = barTop; y < barBottom; ++y)
        for (int x = barX; x < barX + 16; ++x)
            sampleMapColour(1.0 - double(y - barTop) / double(barBottom - barTop - 1),
                            &px[(size_t(y) * size_t(W) + size_t(x)) * 3]);
    const double mid = std::sqrt(lo * hi); // the middle of a log scale
    // Without a font the map keeps its bar, unlabelled.
    drawText({W, H, 3, PixelType::UInt8, px.data()},
             {{barX + 20, barTop + 10, countLabel(hi), 12},
              {barX + 20, (barTop + barBottom) / 2 + 4, countLabel(mid), 12},
              {barX + 20, barBottom, countLabel(lo), 12}},
             reportFontPath());
    const std::filesystem::path path = std::filesystem::path(dir) / (name + ".samples.png");
    const std::string tmp = path.string() + ".tmp.png";
    writeRgb8File(tmp, W, H, px.data());
    std::filesystem::rename(tmp, path);
    return true;
}

} // namespace gpm
