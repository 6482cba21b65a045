// Run-time statistics every render reports: phase times, counters, memory, effects and warnings.
#pragma once

#include <nlohmann/json.hpp>

#include <mutex>
#include <string>
#include <variant>
#include <vector>

namespace gpm {

class RenderStats {
public:
    using Value = std::variant<double, int64_t, std::string, bool>;
    struct Entry {
        std::string section; // "phases", "counts", "memory", "grouping", ...
        std::string key;     // "photon_pass_s", "rays", ...
        Value value;
        std::string unit; // "s", "rays", "B", "%", ""
    };
    struct Effect {
        std::string name; // "spectral", "caustics", "global_map", ...
        bool simulated = false;
        std::string reason;
    };

    // Setting an existing (section, key) replaces its value and keeps its position.
    void set(const std::string& section, const std::string& key, Value v,
             const std::string& unit = "");
    void add(const std::string& section, const std::string& key, double delta,
             const std::string& unit = "");
    void effect(const std::string& name, bool simulated, const std::string& reason);
    void warn(const std::string& message);
    // A named table of numbers (a progressive render's convergence: one row per pass). Setting
    // an existing name replaces it. In JSON under "tables": {name: {columns, units, rows}}.
    struct Table {
        std::string name;
        std::vector<std::string> columns, units;
        std::vector<std::vector<double>> rows;
    };
    void setTable(Table table);
    const Table* table(const std::string& name) const;
    const std::vector<Table>& tables() const { return m_tables; }

    const std::vector<Entry>& entries() const { return m_entries; }
    const std::vector<Effect>& effects() const { return m_effects; }
    const std::vector<std::string>& warnings() const { return m_warnings; }
    const Entry* find(const std::string& section, const std::string& key) const;
    double number(const std::string& section, const std::string& key, double dflt = 0) const;

    nlohmann::json toJson() const;
    std::string toMarkdown() const;
    static RenderStats fromJson(const nlohmann::json& j);

private:
    mutable std::mutex m_mutex;
    std::vector<Entry> m_entries;
    std::vector<Effect> m_effects;
    std::vector<std::string> m_warnings;
    std::vector<Table> m_tables;

public:
    RenderStats() = default;
    RenderStats(const RenderStats& o);
    RenderStats& operator=(const RenderStats& o);
};

// Wall-clock timer for a phase; writes "<name>_s" into section "phases" when stopped.
class ScopedPhase {
public:
    ScopedPhase(RenderStats& stats, std::string name);
    ~ScopedPhase();
    double stop();

private:
    RenderStats& m_stats;
    std::string m_name;
    double m_start;
    bool m_stopped = false;
};

double nowSeconds();
// Peak resident set size of this process in bytes (from /proc/self/status VmHWM).
int64_t peakRssBytes();

} // namespace gpm
