// The statistics tables people read, one model for `gpm render`, `gpm catalog` and the server: a
// short summary (a row per render: the matrix values that made it, integrator, photons, groups,
// phase times, peak memory, NaN samples) or, on request, the long form (a row per statistic:
// item, section, key, value, unit). Written as Markdown (numbers rounded for reading, units in
// the headers), CSV and JSON (numbers exact). Every statistic stays in the render's stats JSON.
#pragma once

#include "core/stats.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gpm {

// One render in a table. `stats` is empty when the render did not succeed (or has not yet).
struct StatsItem {
    std::string name;
    std::string state = "succeeded"; // the job states: queued, running, succeeded, failed, ...
    std::vector<std::pair<std::string, std::string>> matrix; // a catalog item's matrix values
    std::optional<RenderStats> stats;
};

enum class StatsForm { Summary, Long };
// "summary" or "long"; nothing for any other text.
std::optional<StatsForm> parseStatsForm(const std::string& text);

class StatsTable {
public:
    using Cell = std::optional<RenderStats::Value>; // empty: not reported, or does not apply
    struct Column {
        std::string name;
        std::string unit; // "" for text and plain counts
    };

    StatsForm form = StatsForm::Summary;
    std::vector<Column> columns;
    std::vector<std::vector<Cell>> rows; // each as long as `columns`

    // Index of the column called `name`, or -1.
    int column(const std::string& name) const;
    std::string toMarkdown() const; // "-" for an empty cell
    std::string toCsv() const;      // RFC 4180, empty for an empty cell
    // {"form", "columns": [names], "units": [units], "rows": [[cells]]}: numbers as numbers,
    // null for an empty cell.
    nlohmann::json toJson() const;
};

// item, the matrix keys (in the order items first name them), integrator, photons (stored, both
// maps), groups, cluster, merge, photon pass, render, total (s), peak memory (MB), NaN samples,
// state.
StatsTable summaryTable(const std::vector<StatsItem>& items);
// item, section, key, value, unit: each item's matrix values (section "matrix"), then every
// statistic in the order the render reported it.
StatsTable longTable(const std::vector<StatsItem>& items);
StatsTable statsTable(const std::vector<StatsItem>& items, StatsForm form);

} // namespace gpm
