#include "experiments/convergence_plot.h"

#include "experiments/plot.h"

#include <algorithm>
#include <filesystem>

namespace gpm {

bool writeConvergencePlot(const RenderStats& stats, const std::string& dir,
                          const std::string& name) {
    const RenderStats::Table* t = stats.table("convergence");
    if (!t) return false;
    auto column = [&](const std::string& c) -> int {
        auto it = std::find(t->columns.begin(), t->columns.end(), c);
        return it == t->columns.end() ? -1 : int(it - t->columns.begin());
    };
    const int elapsed = column("elapsed"), rmse = column("est_rmse"),
              caustic = column("est_rmse_caustic");
    if (elapsed < 0 || rmse < 0) return false;
    PlotSeries image{"image", {}, {}}, causticSeries{"caustic AOV", {}, {}};
    for (const auto& row : t->rows) {
        if (int(row.size()) <= std::max(elapsed, std::max(rmse, caustic))) continue;
        if (row[size_t(rmse)] > 0) {
            image.x.push_back(row[size_t(elapsed)]);
            image.y.push_back(row[size_t(rmse)]);
        }
        if (caustic >= 0 && row[size_t(caustic)] > 0) {
            causticSeries.x.push_back(row[size_t(elapsed)]);
            causticSeries.y.push_back(row[size_t(caustic)]);
        }
    }
    if (image.x.size() < 2) return false;
    std::vector<PlotSeries> series = {image};
    if (causticSeries.x.size() >= 2) series.push_back(causticSeries);
    PlotOptions o;
    o.title = name + ": estimated RMSE (noise only) against time";
    o.xLabel = "elapsed, s";
    o.yLabel = "estimated RMSE";
    o.logX = o.logY = true;
    const std::filesystem::path base = std::filesystem::path(dir) / name;
    writePlotSvg(base.string() + ".error.svg", series, o);
    writePlotPng(base.string() + ".error.png", series, o);
    return true;
}

} // namespace gpm
