// Line plots as SVG text and as PNG (lines drawn here, labelled and written through
// core/image_file.h).
#include "experiments/plot.h"

#include "core/image_file.h"
#include "engine/output/output.h"
#include "experiments/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace gpm {
namespace {

bool usable(double v, bool logAxis) {
    return std::isfinite(v) && (!logAxis || v > 0);
}
double axisValue(double v, bool logAxis) {
    return logAxis ? std::log10(v) : v;
}

// Plot area inside the margins, in pixels.
struct PlotFrame {
    double left = 70, top = 36, right, bottom;
    PlotRange xr, yr;
    bool logX, logY;
    double px(double x) const {
        double t = (axisValue(x, logX) - xr.lo) / (xr.hi - xr.lo);
        return left + t * (right - left);
    }
    double py(double y) const {
        double t = (axisValue(y, logY) - yr.lo) / (yr.hi - yr.lo);
        return bottom - t * (bottom - top);
    }
};

PlotFrame makeFrame(const std::vector<PlotSeries>& series, const PlotOptions& o) {
    PlotFrame f;
    f.right = o.width - 150.0; // room for the legend
    f.bottom = o.height - 50.0;
    f.logX = o.logX;
    f.logY = o.logY;
    f.xr = plotRange(series, true, o.logX);
    f.yr = plotRange(series, false, o.logY);
    return f;
}

// Tick values in axis units (log axes: whole decades, else ~5 round steps).
std::vector<double> ticks(const PlotRange& r, bool logAxis) {
    std::vector<double> t;
    if (logAxis) {
        // Decades, plus 2 and 5 times each when the range spans fewer than three decades.
        const bool fine = r.hi - r.lo < 3;
        for (double d = std::floor(r.lo); d <= r.hi + 1e-9; d += 1)
            for (double m : {1.0, 2.0, 5.0}) {
                double v = d + std::log10(m);
                if ((m == 1.0 || fine) && v >= r.lo - 1e-9 && v <= r.hi + 1e-9) t.push_back(v);
            }
        if (t.size() < 2) t = {r.lo, r.hi};
        return t;
    }
    double span = r.hi - r.lo, raw = span / 5, mag = std::pow(10, std::floor(std::log10(raw)));
    double step = mag;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) {
            step = m * mag;
            break;
        }
    for (double v = std::ceil(r.lo / step) * step; v <= r.hi + 1e-9 * span; v += step)
        t.push_back(v);
    return t;
}

std::string tickLabel(double axisUnits, bool logAxis) {
    char buf[32];
    double v = logAxis ? std::pow(10, axisUnits) : axisUnits;
    if (!logAxis && std::fabs(v) < 1e-9) v = 0; // no "-0"
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string escapeXml(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<')
            out += "&lt;";
        else if (c == '>')
            out += "&gt;";
        else if (c == '&')
            out += "&amp;";
        else if (c == '"')
            out += "&quot;";
        else
            out += c;
    }
    return out;
}

} // namespace

void plotColour(size_t i, unsigned char rgb[3]) {
    static const unsigned char palette[][3] = {{31, 119, 180},  {214, 39, 40},  {44, 160, 44},
                                               {148, 103, 189}, {255, 127, 14}, {23, 190, 207}};
    for (int c = 0; c < 3; ++c) rgb[c] = palette[i % 6][c];
}

PlotRange plotRange(const std::vector<PlotSeries>& series, bool xAxis, bool logAxis) {
    double lo = INFINITY, hi = -INFINITY;
    for (const PlotSeries& s : series) {
        const std::vector<double>& v = xAxis ? s.x : s.y;
        for (double d : v)
            if (usable(d, logAxis)) {
                lo = std::min(lo, axisValue(d, logAxis));
                hi = std::max(hi, axisValue(d, logAxis));
            }
    }
    if (!(lo <= hi)) return {0, 1};
    if (hi - lo < 1e-12) {
        double pad = logAxis ? 0.5 : std::max(1e-6, std::fabs(lo) * 0.1);
        return {lo - pad, hi + pad};
    }
    double pad = (hi - lo) * 0.04;
    return {lo - pad, hi + pad};
}

std::string plotSvg(const std::vector<PlotSeries>& series, const PlotOptions& o) {
    PlotFrame f = makeFrame(series, o);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << o.width << "\" height=\""
      << o.height << "\" viewBox=\"0 0 " << o.width << ' ' << o.height << "\">\n";
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << "<text x=\"" << o.width / 2
      << "\" y=\"22\" text-anchor=\"middle\" font-family=\"sans-serif\" "
         "font-size=\"15\">"
      << escapeXml(o.title) << "</text>\n";
    s << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\"" << f.right - f.left
      << "\" height=\"" << f.bottom - f.top << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (double t : ticks(f.xr, o.logX)) {
        double x = f.left + (t - f.xr.lo) / (f.xr.hi - f.xr.lo) * (f.right - f.left);
        s << "<line x1=\"" << x << "\" y1=\"" << f.bottom << "\" x2=\"" << x << "\" y2=\""
          << f.bottom + 5 << "\" stroke=\"black\"/><text x=\"" << x << "\" y=\"" << f.bottom + 18
          << "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"11\">"
          << tickLabel(t, o.logX) << "</text>\n";
    }
    for (double t : ticks(f.yr, o.logY)) {
        double y = f.bottom - (t - f.yr.lo) / (f.yr.hi - f.yr.lo) * (f.bottom - f.top);
        s << "<line x1=\"" << f.left - 5 << "\" y1=\"" << y << "\" x2=\"" << f.left << "\" y2=\""
          << y << "\" stroke=\"black\"/><text x=\"" << f.left - 8 << "\" y=\"" << y + 4
          << "\" text-anchor=\"end\" font-family=\"sans-serif\" font-size=\"11\">"
          << tickLabel(t, o.logY) << "</text>\n";
    }
    s << "<text x=\"" << (f.left + f.right) / 2 << "\" y=\"" << o.height - 12
      << "\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"12\">"
      << escapeXml(o.xLabel) << "</text>\n";
    s << "<text transform=\"translate(16," << (f.top + f.bottom) / 2
      << ") rotate(-90)\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"12\">"
      << escapeXml(o.yLabel) << "</text>\n";
    for (size_t i = 0; i < series.size(); ++i) {
        unsigned char c[3];
        plotColour(i, c);
        char colour[16];
        std::snprintf(colour, sizeof colour, "#%02x%02x%02x", c[0], c[1], c[2]);
        const PlotSeries& p = series[i];
        s << "<polyline class=\"series\" data-name=\"" << escapeXml(p.name)
          << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
        size_t n = std::min(p.x.size(), p.y.size());
        for (size_t k = 0; k < n; ++k)
            if (usable(p.x[k], o.logX) && usable(p.y[k], o.logY))
                s << f.px(p.x[k]) << ',' << f.py(p.y[k]) << ' ';
        s << "\"/>\n";
        for (size_t k = 0; k < n; ++k)
            if (usable(p.x[k], o.logX) && usable(p.y[k], o.logY))
                s << "<circle cx=\"" << f.px(p.x[k]) << "\" cy=\"" << f.py(p.y[k])
                  << "\" r=\"3\" fill=\"" << colour << "\"/>\n";
        double ly = f.top + 10 + 20.0 * double(i);
        s << "<line x1=\"" << f.right + 12 << "\" y1=\"" << ly << "\" x2=\"" << f.right + 36
          << "\" y2=\"" << ly << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/><text x=\""
          << f.right + 42 << "\" y=\"" << ly + 4
          << "\" font-family=\"sans-serif\" font-size=\"12\">" << escapeXml(p.name) << "</text>\n";
    }
    s << "</svg>\n";
    return s.str();
}

void writePlotSvg(const std::string& path, const std::vector<PlotSeries>& series,
                  const PlotOptions& options) {
    writeTextFile(path, plotSvg(series, options));
}

namespace {

// An RGB8 canvas with thick anti-aliasing-free lines (enough for a report plot).
struct Canvas {
    int w, h;
    std::vector<unsigned char> px;
    Canvas(int width, int height) : w(width), h(height), px(size_t(width) * height * 3, 255) {}
    void dot(int x, int y, const unsigned char c[3], int r = 1) {
        for (int dy = -r + 1; dy < r; ++dy)
            for (int dx = -r + 1; dx < r; ++dx) {
                int X = x + dx, Y = y + dy;
                if (X < 0 || Y < 0 || X >= w || Y >= h) continue;
                for (int k = 0; k < 3; ++k) px[(size_t(Y) * w + X) * 3 + k] = c[k];
            }
    }
    void line(double x0, double y0, double x1, double y1, const unsigned char c[3], int r = 1) {
        int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
        for (int i = 0; i <= steps; ++i) {
            double t = double(i) / steps;
            dot(int(std::lround(x0 + t * (x1 - x0))), int(std::lround(y0 + t * (y1 - y0))), c, r);
        }
    }
};

} // namespace

void writePlotPng(const std::string& path, const std::vector<PlotSeries>& series,
                  const PlotOptions& o) {
    PlotFrame f = makeFrame(series, o);
    Canvas cv(o.width, o.height);
    const unsigned char black[3] = {0, 0, 0}, grey[3] = {200, 200, 200};
    std::vector<std::pair<double, std::string>> xt, yt;
    for (double t : ticks(f.xr, o.logX)) {
        double x = f.left + (t - f.xr.lo) / (f.xr.hi - f.xr.lo) * (f.right - f.left);
        cv.line(x, f.top, x, f.bottom, grey);
        cv.line(x, f.bottom, x, f.bottom + 5, black);
        xt.push_back({x, tickLabel(t, o.logX)});
    }
    for (double t : ticks(f.yr, o.logY)) {
        double y = f.bottom - (t - f.yr.lo) / (f.yr.hi - f.yr.lo) * (f.bottom - f.top);
        cv.line(f.left, y, f.right, y, grey);
        cv.line(f.left - 5, y, f.left, y, black);
        yt.push_back({y, tickLabel(t, o.logY)});
    }
    cv.line(f.left, f.top, f.right, f.top, black);
    cv.line(f.left, f.bottom, f.right, f.bottom, black);
    cv.line(f.left, f.top, f.left, f.bottom, black);
    cv.line(f.right, f.top, f.right, f.bottom, black);
    for (size_t i = 0; i < series.size(); ++i) {
        unsigned char c[3];
        plotColour(i, c);
        const PlotSeries& p = series[i];
        size_t n = std::min(p.x.size(), p.y.size());
        bool have = false;
        double lx = 0, ly = 0;
        for (size_t k = 0; k < n; ++k) {
            if (!usable(p.x[k], o.logX) || !usable(p.y[k], o.logY)) continue;
            double x = f.px(p.x[k]), y = f.py(p.y[k]);
            if (have) cv.line(lx, ly, x, y, c, 2);
            cv.dot(int(x), int(y), c, 4);
            lx = x, ly = y, have = true;
        }
        double legendY = f.top + 10 + 20.0 * double(i);
        cv.line(f.right + 12, legendY, f.right + 36, legendY, c, 2);
    }
    // Labels need a font (fonts-dejavu-core); without one the plot keeps its lines and ticks.
    std::vector<TextLabel> text;
    text.push_back({o.width / 2 - int(o.title.size()) * 4, 24, o.title, 16});
    for (auto& [x, s] : xt) text.push_back({int(x) - int(s.size()) * 3, int(f.bottom) + 20, s, 12});
    for (auto& [y, s] : yt)
        text.push_back({std::max(2, int(f.left) - 8 - int(s.size()) * 7), int(y) + 4, s, 12});
    text.push_back(
        {int((f.left + f.right) / 2) - int(o.xLabel.size()) * 3, o.height - 10, o.xLabel, 13});
    text.push_back({4, int(f.top) - 8, o.yLabel, 13});
    for (size_t i = 0; i < series.size(); ++i)
        text.push_back({int(f.right) + 42, int(f.top + 14 + 20.0 * double(i)), series[i].name, 12});
    drawText({o.width, o.height, 3, PixelType::UInt8, cv.px.data()}, text, reportFontPath());
    std::string tmp = path + ".tmp.png";
    writeRgb8File(tmp, o.width, o.height, cv.px.data());
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

} // namespace gpm
