#include "experiments/heat_map.h"

#include "core/image_file.h"
#include "engine/output/output.h"
#include "experiments/contact_sheet.h"
#include "experiments/sample_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace gpm {

namespace {

constexpr int kCell = 64, kLeft = 110, kTop = 50, kBottom = 60, kRight = 20;

struct HeatLayout {
    int columns = 0, rows = 0, width = 0, height = 0;
    double lo = 0, hi = 1;
    explicit HeatLayout(const HeatMap& m) {
        columns = int(m.xValues.size());
        rows = int(m.yValues.size());
        width = kLeft + columns * kCell + kRight;
        height = kTop + rows * kCell + kBottom;
        lo = INFINITY, hi = -INFINITY;
        for (const auto& row : m.values)
            for (double v : row)
                if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
        if (!(hi > lo)) lo = std::isfinite(lo) ? lo - 1 : 0, hi = lo + 2;
    }
    double position(double v) const { return (v - lo) / (hi - lo); }
    // Row 0 at the bottom, like a plot's y axis.
    int cellX(int c) const { return kLeft + c * kCell; }
    int cellY(int r) const { return kTop + (rows - 1 - r) * kCell; }
};

double valueAt(const HeatMap& m, int r, int c) {
    if (r < 0 || size_t(r) >= m.values.size() || c < 0 || size_t(c) >= m.values[size_t(r)].size())
        return NAN;
    return m.values[size_t(r)][size_t(c)];
}

// A cell's value and its colour on the ramp (grey: no value).
double cellColour(const HeatMap& m, const HeatLayout& L, int r, int c, unsigned char rgb[3]) {
    const double v = valueAt(m, r, c);
    rgb[0] = rgb[1] = rgb[2] = 230;
    if (std::isfinite(v)) sampleMapColour(L.position(v), rgb);
    return v;
}

std::string cellText(double v) {
    if (!std::isfinite(v)) return "-";
    char b[32];
    std::snprintf(b, sizeof b, std::abs(v) >= 100 ? "%.0f" : "%.3g", v);
    return b;
}

} // namespace

std::string heatMapSvg(const HeatMap& m) {
    const HeatLayout L(m);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << L.width << "\" height=\""
      << L.height << "\" font-family=\"DejaVu Sans, sans-serif\">\n";
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << "<text x=\"" << L.width / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">"
      << m.title << "</text>\n";
    for (int r = 0; r < L.rows; ++r)
        for (int c = 0; c < L.columns; ++c) {
            unsigned char rgb[3];
            const double v = cellColour(m, L, r, c, rgb);
            const bool mark = r == m.markRow && c == m.markColumn;
            s << "<rect x=\"" << L.cellX(c) << "\" y=\"" << L.cellY(r) << "\" width=\"" << kCell
              << "\" height=\"" << kCell << "\" fill=\"rgb(" << int(rgb[0]) << "," << int(rgb[1])
              << "," << int(rgb[2]) << ")\" stroke=\"" << (mark ? "black" : "white")
              << "\" stroke-width=\"" << (mark ? 4 : 1) << "\"/>\n";
            const bool dark = std::isfinite(v) && L.position(v) < 0.55;
            s << "<text x=\"" << L.cellX(c) + kCell / 2 << "\" y=\"" << L.cellY(r) + kCell / 2 + 5
              << "\" text-anchor=\"middle\" font-size=\"13\" fill=\"" << (dark ? "white" : "black")
              << "\">" << cellText(v) << "</text>\n";
        }
    for (int c = 0; c < L.columns; ++c)
        s << "<text x=\"" << L.cellX(c) + kCell / 2 << "\" y=\"" << kTop + L.rows * kCell + 18
          << "\" text-anchor=\"middle\" font-size=\"12\">" << m.xValues[size_t(c)] << "</text>\n";
    for (int r = 0; r < L.rows; ++r)
        s << "<text x=\"" << kLeft - 8 << "\" y=\"" << L.cellY(r) + kCell / 2 + 4
          << "\" text-anchor=\"end\" font-size=\"12\">" << m.yValues[size_t(r)] << "</text>\n";
    s << "<text x=\"" << kLeft + L.columns * kCell / 2 << "\" y=\"" << L.height - 14
      << "\" text-anchor=\"middle\" font-size=\"13\">" << m.xLabel << "</text>\n";
    s << "<text x=\"14\" y=\"" << kTop + L.rows * kCell / 2
      << "\" font-size=\"13\" transform=\"rotate(-90 14 " << kTop + L.rows * kCell / 2
      << ")\" text-anchor=\"middle\">" << m.yLabel << "</text>\n";
    s << "</svg>\n";
    return s.str();
}

void writeHeatMap(const std::string& path, const HeatMap& m) {
    writeTextFile(path + ".svg", heatMapSvg(m));
    const HeatLayout L(m);
    std::vector<unsigned char> px(size_t(L.width) * size_t(L.height) * 3, 255);
    for (int r = 0; r < L.rows; ++r)
        for (int c = 0; c < L.columns; ++c) {
            unsigned char rgb[3];
            cellColour(m, L, r, c, rgb);
            const bool mark = r == m.markRow && c == m.markColumn;
            const int border = mark ? 4 : 1;
            for (int y = 0; y < kCell; ++y)
                for (int x = 0; x < kCell; ++x) {
                    const bool edge =
                        x < border || y < border || x >= kCell - border || y >= kCell - border;
                    unsigned char* p =
                        &px[(size_t(L.cellY(r) + y) * size_t(L.width) + size_t(L.cellX(c) + x)) *
                            3];
                    for (int k = 0; k < 3; ++k) p[k] = edge ? (mark ? 0 : 255) : rgb[k];
                }
        }
    const std::array<float, 3> ink{0, 0, 0}, white{1, 1, 1};
    std::vector<TextLabel> text;
    text.push_back({L.width / 2 - int(m.title.size()) * 4, 24, m.title, 16, ink});
    for (int r = 0; r < L.rows; ++r)
        for (int c = 0; c < L.columns; ++c) {
            const double v = valueAt(m, r, c);
            const std::string t = cellText(v);
            const bool dark = std::isfinite(v) && L.position(v) < 0.55;
            text.push_back({L.cellX(c) + kCell / 2 - int(t.size()) * 4, L.cellY(r) + kCell / 2 + 5,
                            t, 13, dark ? white : ink});
        }
    for (int c = 0; c < L.columns; ++c)
        text.push_back({L.cellX(c) + kCell / 2 - int(m.xValues[size_t(c)].size()) * 3,
                        kTop + L.rows * kCell + 18, m.xValues[size_t(c)], 12, ink});
    for (int r = 0; r < L.rows; ++r)
        text.push_back({std::max(2, kLeft - 8 - int(m.yValues[size_t(r)].size()) * 7),
                        L.cellY(r) + kCell / 2 + 4, m.yValues[size_t(r)], 12, ink});
    text.push_back({kLeft + L.columns * kCell / 2 - int(m.xLabel.size()) * 3, L.height - 14,
                    m.xLabel, 13, ink});
    text.push_back({4, kTop - 10, m.yLabel, 13, ink});
    drawText({L.width, L.height, 3, PixelType::UInt8, px.data()}, text, reportFontPath());
    const std::string tmp = path + ".tmp.png";
    writeRgb8File(tmp, L.width, L.height, px.data());
    std::filesystem::rename(tmp, path + ".png");
}

} // namespace gpm
