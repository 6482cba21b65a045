// The summary and long statistics tables and their Markdown, CSV and JSON text.
#include "experiments/stats_table.h"

#include "experiments/table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace gpm {
namespace {

using Cell = StatsTable::Cell;

std::optional<double> numberOf(const RenderStats& s, const char* section, const char* key) {
    const RenderStats::Entry* e = s.find(section, key);
    if (!e) return std::nullopt;
    if (auto d = std::get_if<double>(&e->value)) return *d;
    if (auto i = std::get_if<int64_t>(&e->value)) return double(*i);
    return std::nullopt;
}

// The sum of the counts that are reported, as an integer; empty when none is.
Cell countSum(const RenderStats& s, const char* section, std::initializer_list<const char*> keys) {
    std::optional<double> sum;
    for (const char* k : keys)
        if (auto v = numberOf(s, section, k)) sum = sum.value_or(0) + *v;
    if (!sum) return std::nullopt;
    return RenderStats::Value(int64_t(std::llround(*sum)));
}

Cell seconds(const RenderStats& s, const char* key) {
    auto v = numberOf(s, "phases", key);
    return v ? Cell(RenderStats::Value(*v)) : std::nullopt;
}

// Rounded for reading: integers exact, other numbers to 4 significant digits (whole numbers from
// 10,000 up, never an exponent for a time or a size).
std::string readable(const RenderStats::Value& v) {
    if (auto i = std::get_if<int64_t>(&v)) return std::to_string(*i);
    if (auto b = std::get_if<bool>(&v)) return *b ? "yes" : "no";
    if (auto s = std::get_if<std::string>(&v)) return *s;
    const double d = std::get<double>(v);
    if (!std::isfinite(d)) return std::isnan(d) ? "nan" : (d > 0 ? "inf" : "-inf");
    char buf[48];
    if (std::abs(d) >= 1e4 && std::abs(d) < 1e15)
        std::snprintf(buf, sizeof buf, "%.0f", d);
    else
        std::snprintf(buf, sizeof buf, "%.4g", d);
    return buf;
}

nlohmann::json jsonOf(const Cell& c) {
    if (!c) return nullptr;
    return std::visit([](const auto& v) { return nlohmann::json(v); }, *c);
}

// Exact: the shortest text that reads back as the same double (as the stats JSON has it).
std::string exact(const Cell& c) {
    if (!c) return "";
    if (auto s = std::get_if<std::string>(&*c)) return *s;
    return jsonOf(c).dump();
}

std::string header(const StatsTable::Column& c) {
    return c.unit.empty() ? c.name : c.name + " (" + c.unit + ")";
}

ResultTable textTable(const StatsTable& t, bool forReading) {
    ResultTable r;
    for (auto& c : t.columns) r.headers.push_back(header(c));
    for (auto& row : t.rows) {
        std::vector<std::string> cells;
        for (auto& c : row) cells.push_back(forReading ? (c ? readable(*c) : "-") : exact(c));
        r.rows.push_back(std::move(cells));
    }
    return r;
}

Cell text(const std::string& s) {
    return RenderStats::Value(s);
}

} // namespace

std::optional<StatsForm> parseStatsForm(const std::string& text) {
    if (text == "summary") return StatsForm::Summary;
    if (text == "long") return StatsForm::Long;
    return std::nullopt;
}

int StatsTable::column(const std::string& name) const {
    for (size_t i = 0; i < columns.size(); ++i)
        if (columns[i].name == name) return int(i);
    return -1;
}

std::string StatsTable::toMarkdown() const {
    return textTable(*this, true).toMarkdown();
}

std::string StatsTable::toCsv() const {
    return textTable(*this, false).toCsv();
}

nlohmann::json StatsTable::toJson() const {
    nlohmann::json names = nlohmann::json::array(), units = nlohmann::json::array(),
                   body = nlohmann::json::array();
    for (auto& c : columns) {
        names.push_back(c.name);
        units.push_back(c.unit);
    }
    for (auto& row : rows) {
        nlohmann::json r = nlohmann::json::array();
        for (auto& c : row) r.push_back(jsonOf(c));
        body.push_back(std::move(r));
    }
    return {{"form", form == StatsForm::Summary ? "summary" : "long"},
            {"columns", names},
            {"units", units},
            {"rows", body}};
}

StatsTable summaryTable(const std::vector<StatsItem>& items) {
    StatsTable t;
    t.form = StatsForm::Summary;
    std::vector<std::string> keys;
    for (auto& item : items)
        for (auto& [k, v] : item.matrix)
            if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    t.columns.push_back({"item", ""});
    for (auto& k : keys) t.columns.push_back({k, ""});
    for (const char* name : {"integrator", "photons", "groups"}) t.columns.push_back({name, ""});
    for (const char* name : {"cluster", "merge", "photon pass", "render", "total"})
        t.columns.push_back({name, "s"});
    t.columns.push_back({"peak memory", "MB"});
    t.columns.push_back({"NaN samples", ""});
    t.columns.push_back({"state", ""});
    for (auto& item : items) {
        std::vector<Cell> row = {text(item.name)};
        for (auto& k : keys) {
            auto it = std::find_if(item.matrix.begin(), item.matrix.end(),
                                   [&](auto& kv) { return kv.first == k; });
            row.push_back(it == item.matrix.end() ? Cell() : text(it->second));
        }
        if (item.stats) {
            const RenderStats& s = *item.stats;
            const RenderStats::Entry* integrator = s.find("scene", "integrator");
            row.push_back(integrator ? Cell(integrator->value) : std::nullopt);
            row.push_back(countSum(s, "photons", {"caustic_stored", "global_stored"}));
            row.push_back(countSum(s, "grouping", {"caustic_groups", "global_groups"}));
            for (const char* k : {"cluster_s", "merge_s", "photon_pass_s", "render_s", "total_s"})
                row.push_back(seconds(s, k));
            auto peak = numberOf(s, "memory", "peak_rss");
            row.push_back(peak ? Cell(RenderStats::Value(*peak / 1e6)) : std::nullopt);
            Cell nan = countSum(s, "image", {"nan_samples"});
            row.push_back(nan ? nan : countSum(s, "counts", {"nan_samples"}));
        }
        row.resize(t.columns.size() - 1);
        row.push_back(text(item.state));
        t.rows.push_back(std::move(row));
    }
    return t;
}

StatsTable longTable(const std::vector<StatsItem>& items) {
    StatsTable t;
    t.form = StatsForm::Long;
    t.columns = {{"item", ""}, {"section", ""}, {"key", ""}, {"value", ""}, {"unit", ""}};
    for (auto& item : items) {
        for (auto& [k, v] : item.matrix)
            t.rows.push_back({text(item.name), text("matrix"), text(k), text(v), text("")});
        if (!item.stats) continue;
        // Sections and keys in the stats JSON's order (sorted), so a render read back from its
        // file gives the same rows as the one just made.
        std::vector<const RenderStats::Entry*> entries;
        for (auto& e : item.stats->entries()) entries.push_back(&e);
        std::stable_sort(entries.begin(), entries.end(), [](auto* a, auto* b) {
            return std::tie(a->section, a->key) < std::tie(b->section, b->key);
        });
        for (auto* e : entries)
            t.rows.push_back(
                {text(item.name), text(e->section), text(e->key), Cell(e->value), text(e->unit)});
    }
    return t;
}

StatsTable statsTable(const std::vector<StatsItem>& items, StatsForm form) {
    return form == StatsForm::Summary ? summaryTable(items) : longTable(items);
}

} // namespace gpm
