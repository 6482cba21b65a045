// Small line plots for reports (valid-share curves, error against time): SVG as text and a PNG
// rasterised here, so reports need no plotting tool.
#pragma once

#include <string>
#include <vector>

namespace gpm {

struct PlotSeries {
    std::string name;
    std::vector<double> x, y;
};

struct PlotOptions {
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;
    int width = 640, height = 420;
};

// Axis range [lo, hi] of the finite (and, for log axes, positive) values; padded when flat.
struct PlotRange {
    double lo = 0, hi = 1;
};
PlotRange plotRange(const std::vector<PlotSeries>& series, bool xAxis, bool logAxis);

// The plot as an SVG document (one polyline + point markers per series, axes, ticks, legend).
std::string plotSvg(const std::vector<PlotSeries>& series, const PlotOptions& options);
// Writes both files; throws std::runtime_error when a file cannot be written.
void writePlotSvg(const std::string& path, const std::vector<PlotSeries>& series,
                  const PlotOptions& options);
void writePlotPng(const std::string& path, const std::vector<PlotSeries>& series,
                  const PlotOptions& options);

// The colour of series i (RGB 0..255), shared by the SVG and the PNG.
void plotColour(size_t i, unsigned char rgb[3]);

} // namespace gpm
