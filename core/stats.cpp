// RenderStats storage and its JSON / Markdown forms.
#include "core/stats.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace gpm {

RenderStats::RenderStats(const RenderStats& o) {
    std::lock_guard<std::mutex> lk(o.m_mutex);
    m_entries = o.m_entries;
    m_effects = o.m_effects;
    m_warnings = o.m_warnings;
    m_tables = o.m_tables;
}

RenderStats& RenderStats::operator=(const RenderStats& o) {
    if (this == &o) return *this;
    std::scoped_lock lk(m_mutex, o.m_mutex);
    m_entries = o.m_entries;
    m_effects = o.m_effects;
    m_warnings = o.m_warnings;
    m_tables = o.m_tables;
    return *this;
}

void RenderStats::set(const std::string& section, const std::string& key, Value v,
                      const std::string& unit) {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& e : m_entries)
        if (e.section == section && e.key == key) {
            e.value = std::move(v);
            if (!unit.empty()) e.unit = unit;
            return;
        }
    m_entries.push_back({section, key, std::move(v), unit});
}

void RenderStats::add(const std::string& section, const std::string& key, double delta,
                      const std::string& unit) {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& e : m_entries)
        if (e.section == section && e.key == key) {
            if (auto* d = std::get_if<double>(&e.value))
                *d += delta;
            else if (auto* i = std::get_if<int64_t>(&e.value))
                *i += int64_t(delta);
            return;
        }
    m_entries.push_back({section, key, delta, unit});
}

void RenderStats::effect(const std::string& name, bool simulated, const std::string& reason) {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& e : m_effects)
        if (e.name == name) {
            e.simulated = simulated;
            e.reason = reason;
            return;
        }
    m_effects.push_back({name, simulated, reason});
}

void RenderStats::warn(const std::string& message) {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& w : m_warnings)
        if (w == message) return;
    m_warnings.push_back(message);
}

const RenderStats::Entry* RenderStats::find(const std::string& section,
                                            const std::string& key) const {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& e : m_entries)
        if (e.section == section && e.key == key) return &e;
    return nullptr;
}

double RenderStats::number(const std::string& section, const std::string& key, double dflt) const {
    const Entry* e = find(section, key);
    if (!e) return dflt;
    if (auto* d = std::get_if<double>(&e->value)) return *d;
    if (auto* i = std::get_if<int64_t>(&e->value)) return double(*i);
    if (auto* b = std::get_if<bool>(&e->value)) return *b ? 1.0 : 0.0;
    return dflt;
}

void RenderStats::setTable(Table table) {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& t : m_tables)
        if (t.name == table.name) {
            t = std::move(table);
            return;
        }
    m_tables.push_back(std::move(table));
}

const RenderStats::Table* RenderStats::table(const std::string& name) const {
    std::lock_guard<std::mutex> lk(m_mutex);
    for (auto& t : m_tables)
        if (t.name == name) return &t;
    return nullptr;
}

static nlohmann::json valueToJson(const RenderStats::Value& v) {
    return std::visit([](auto&& x) -> nlohmann::json { return x; }, v);
}

nlohmann::json RenderStats::toJson() const {
    std::lock_guard<std::mutex> lk(m_mutex);
    nlohmann::json j = nlohmann::json::object();
    nlohmann::json sections = nlohmann::json::object();
    nlohmann::json units = nlohmann::json::object();
    for (auto& e : m_entries) {
        sections[e.section][e.key] = valueToJson(e.value);
        if (!e.unit.empty()) units[e.section + "." + e.key] = e.unit;
    }
    j["stats"] = sections;
    j["units"] = units;
    nlohmann::json effects = nlohmann::json::array();
    for (auto& e : m_effects)
        effects.push_back({{"name", e.name}, {"simulated", e.simulated}, {"reason", e.reason}});
    j["effects"] = effects;
    j["warnings"] = m_warnings;
    if (!m_tables.empty()) {
        nlohmann::json tables = nlohmann::json::object();
        for (auto& t : m_tables)
            tables[t.name] = {{"columns", t.columns}, {"units", t.units}, {"rows", t.rows}};
        j["tables"] = tables;
    }
    return j;
}

RenderStats RenderStats::fromJson(const nlohmann::json& j) {
    RenderStats s;
    // Bind to locals: iterating items() of a temporary returned by value() would dangle.
    const nlohmann::json units = j.value("units", nlohmann::json::object());
    const nlohmann::json stats = j.value("stats", nlohmann::json::object());
    for (auto& [section, obj] : stats.items())
        for (auto& [key, v] : obj.items()) {
            std::string unit = units.value(section + "." + key, std::string());
            if (v.is_boolean())
                s.set(section, key, v.get<bool>(), unit);
            else if (v.is_number_integer())
                s.set(section, key, v.get<int64_t>(), unit);
            else if (v.is_number())
                s.set(section, key, v.get<double>(), unit);
            else if (v.is_string())
                s.set(section, key, v.get<std::string>(), unit);
            else
                s.set(section, key, v.dump(), unit);
        }
    const nlohmann::json effects = j.value("effects", nlohmann::json::array());
    for (auto& e : effects)
        s.effect(e.value("name", ""), e.value("simulated", false), e.value("reason", ""));
    const nlohmann::json warnings = j.value("warnings", nlohmann::json::array());
    for (auto& w : warnings) s.warn(w.get<std::string>());
    const nlohmann::json tables = j.value("tables", nlohmann::json::object());
    for (auto& [name, t] : tables.items()) {
        Table table;
        table.name = name;
        table.columns = t.value("columns", std::vector<std::string>{});
        table.units = t.value("units", std::vector<std::string>{});
        table.rows = t.value("rows", std::vector<std::vector<double>>{});
        s.setTable(std::move(table));
    }
    return s;
}

static std::string formatValue(const RenderStats::Value& v) {
    if (auto* d = std::get_if<double>(&v)) {
        char buf[64];
        double a = std::abs(*d);
        if (a != 0 && (a >= 1e7 || a < 1e-3))
            std::snprintf(buf, sizeof buf, "%.4g", *d);
        else
            std::snprintf(buf, sizeof buf, "%.4f", *d);
        std::string s = buf;
        // Trim trailing zeros of fixed notation for readability.
        if (s.find('.') != std::string::npos && s.find('e') == std::string::npos) {
            while (!s.empty() && s.back() == '0') s.pop_back();
            if (!s.empty() && s.back() == '.') s.pop_back();
        }
        return s;
    }
    if (auto* i = std::get_if<int64_t>(&v)) return std::to_string(*i);
    if (auto* b = std::get_if<bool>(&v)) return *b ? "yes" : "no";
    return std::get<std::string>(v);
}

std::string RenderStats::toMarkdown() const {
    std::lock_guard<std::mutex> lk(m_mutex);
    std::ostringstream os;
    os << "| section | statistic | value | unit |\n|---|---|---|---|\n";
    for (auto& e : m_entries)
        os << "| " << e.section << " | " << e.key << " | " << formatValue(e.value) << " | "
           << e.unit << " |\n";
    if (!m_effects.empty()) {
        os << "\n| effect | simulated | why |\n|---|---|---|\n";
        for (auto& e : m_effects)
            os << "| " << e.name << " | " << (e.simulated ? "yes" : "no") << " | " << e.reason
               << " |\n";
    }
    if (!m_warnings.empty()) {
        os << "\nWarnings:\n";
        for (auto& w : m_warnings) os << "- " << w << "\n";
    }
    for (auto& t : m_tables) {
        os << "\n" << t.name << ":\n\n|";
        for (size_t c = 0; c < t.columns.size(); ++c)
            os << " " << t.columns[c]
               << (c < t.units.size() && !t.units[c].empty() ? " (" + t.units[c] + ")" : "")
               << " |";
        os << "\n|";
        for (size_t c = 0; c < t.columns.size(); ++c) os << "---|";
        os << "\n";
        for (auto& row : t.rows) {
            os << "|";
            for (double v : row) os << " " << formatValue(v) << " |";
            os << "\n";
        }
    }
    return os.str();
}

double nowSeconds() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {
// Every mark folded by a reset, in order, so a phase that spans later resets (a nested phase,
// or another render's) still sees the peaks they cut off. The last kKeptMarks are kept.
constexpr size_t kKeptMarks = 4096;
std::mutex g_marksMutex;
std::vector<int64_t> g_marks; // ring of folded marks
uint64_t g_markCount = 0;     // marks folded so far
int64_t g_peakBeforeReset = 0;

int64_t foldedSince(uint64_t first) {
    int64_t peak = 0;
    uint64_t lo = std::max(first, g_markCount > kKeptMarks ? g_markCount - kKeptMarks : 0);
    for (uint64_t i = lo; i < g_markCount; ++i) peak = std::max(peak, g_marks[i % kKeptMarks]);
    return peak;
}
} // namespace

int64_t peakRssBytes() {
    std::lock_guard<std::mutex> lk(g_marksMutex); // never between a fold and its reset
    return std::max(g_peakBeforeReset, highWaterRssBytes());
}

bool resetHighWaterRss(uint64_t* markIndex) {
    std::lock_guard<std::mutex> lk(g_marksMutex);
    int64_t now = highWaterRssBytes();
    g_peakBeforeReset = std::max(g_peakBeforeReset, now);
    if (g_marks.size() < kKeptMarks) g_marks.resize(kKeptMarks, 0);
    g_marks[g_markCount % kKeptMarks] = now;
    ++g_markCount;
    if (markIndex) *markIndex = g_markCount;
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    return bool(f);
}

int64_t peakRssSince(uint64_t markIndex) {
    std::lock_guard<std::mutex> lk(g_marksMutex);
    return std::max(foldedSince(markIndex), highWaterRssBytes());
}

int64_t highWaterRssBytes() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) {
            std::istringstream is(line.substr(6));
            int64_t kb = 0;
            is >> kb;
            return kb * 1024;
        }
    return 0;
}

PhaseMemory::PhaseMemory(RenderStats& stats, std::string name)
    : m_stats(stats), m_name(std::move(name)) {
    if (!resetHighWaterRss(&m_mark)) m_stopped = true; // no per-phase mark here: report none
}

PhaseMemory::~PhaseMemory() {
    stop();
}

void PhaseMemory::stop() {
    if (m_stopped) return;
    m_stopped = true;
    m_stats.set("memory", "peak_rss_" + m_name, peakRssSince(m_mark), "B");
}

ScopedPhase::ScopedPhase(RenderStats& stats, std::string name)
    : m_stats(stats), m_name(std::move(name)), m_start(nowSeconds()), m_memory(stats, m_name) {}

ScopedPhase::~ScopedPhase() {
    stop();
}

double ScopedPhase::stop() {
    double dt = nowSeconds() - m_start;
    if (!m_stopped) {
        m_stats.set("phases", m_name + "_s", dt, "s");
        m_memory.stop();
        m_stopped = true;
    }
    return dt;
}

} // namespace gpm
