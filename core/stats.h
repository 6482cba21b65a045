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

// Peak memory of a phase: the kernel's high-water mark is reset where the phase starts, and
// "peak_rss_<name>" (section "memory") is the process's peak from then until stop(). The mark is
// the process's, so phases of renders running side by side (the job server) count each other.
class PhaseMemory {
public:
    PhaseMemory(RenderStats& stats, std::string name);
    ~PhaseMemory();
    void stop();

private:
    RenderStats& m_stats;
    std::string m_name;
    uint64_t m_mark = 0;
    bool m_stopped = false;
};

// Wall-clock timer for a phase; writes "<name>_s" into section "phases" when stopped, and the
// phase's peak memory (PhaseMemory).
class ScopedPhase {
public:
    ScopedPhase(RenderStats& stats, std::string name);
    ~ScopedPhase();
    double stop();

private:
    RenderStats& m_stats;
    std::string m_name;
    double m_start;
    PhaseMemory m_memory;
    bool m_stopped = false;
};

double nowSeconds();
// Peak resident set size of this process in bytes since it started: the kernel's high-water mark
// (/proc/self/status VmHWM), and the marks PhaseMemory read before resetting it.
int64_t peakRssBytes();
// The kernel's high-water mark alone (since the last reset).
int64_t highWaterRssBytes();
// Folds the current mark into peakRssBytes(), then lowers the mark to the resident size now
// (/proc/self/clear_refs "5"); *markIndex (if given) names this reset for peakRssSince. False
// where the kernel refuses.
bool resetHighWaterRss(uint64_t* markIndex = nullptr);
// The process's peak since reset markIndex: the kernel's mark and every mark folded after it.
int64_t peakRssSince(uint64_t markIndex);

} // namespace gpm
