// Typed, range-checked reads of yaml-cpp nodes with located errors, and "did you mean" matching.
#include "sceneformat/yaml_read.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gpm::detail {

// Optimal string alignment distance: insertions, deletions, substitutions and adjacent
// transpositions ("gmp" -> "gpm") each cost 1.
size_t editDistance(const std::string& a, const std::string& b) {
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    for (size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (size_t i = 1; i <= n; ++i)
        for (size_t j = 1; j <= m; ++j) {
            size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[n][m];
}

static std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower((unsigned char)c));
    return s;
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
    std::string best;
    size_t bestD = SIZE_MAX;
    std::string lw = lower(word);
    for (const std::string& c : candidates) {
        size_t d = lower(c) == lw ? 0 : editDistance(lw, lower(c));
        if (d < bestD) {
            bestD = d;
            best = c;
        }
    }
    // Allow more edits for longer words: 1 up to 4 letters, 2 up to 8, then 3.
    size_t limit = word.size() <= 4 ? 1 : (word.size() <= 8 ? 2 : 3);
    return bestD <= limit ? best : "";
}

std::string joinList(const std::vector<std::string>& items) {
    std::string s;
    for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
    return s;
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
    std::string n = nearest(word, candidates);
    if (!n.empty()) return " (did you mean \"" + n + "\"?)";
    if (candidates.empty()) return "";
    if (candidates.size() <= 12) return "; expected one of: " + joinList(candidates);
    return "";
}

static std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string Range::describe() const {
    bool hasLo = lo > -1e299, hasHi = hi < 1e299;
    if (hasLo && hasHi && !loOpen && !hiOpen) return "between " + num(lo) + " and " + num(hi);
    std::string s;
    if (hasLo) s += (loOpen ? "> " : ">= ") + num(lo);
    if (hasHi) s += std::string(hasLo ? " and " : "") + (hiOpen ? "< " : "<= ") + num(hi);
    return s.empty() ? "any number" : s;
}

static void markOf(const YAML::Node& n, int& line, int& col) {
    line = col = 0;
    try {
        YAML::Mark m = n.Mark();
        if (m.line >= 0) {
            line = m.line + 1;
            col = m.column + 1;
        }
    } catch (const std::exception&) {
    }
}

void Reader::errorAt(int line, int column, const std::string& path, const std::string& msg,
                     bool warn) {
    SceneError e;
    e.file = m_file;
    e.line = line;
    e.column = column;
    e.path = path;
    e.message = msg;
    e.warning = warn;
    m_errors.push_back(std::move(e));
}

void Reader::errorIn(const std::string& file, int line, int column, const std::string& path,
                     const std::string& msg) {
    errorAt(line, column, path, msg);
    m_errors.back().file = file;
}

void Reader::noteNulls(const YAML::Node& map) {
    if (!map.IsMap()) return;
    for (auto it = map.begin(); it != map.end(); ++it)
        if (it->second.IsNull()) m_nullKeys.emplace_back(it->second, it->first.Mark());
}

void Reader::error(const YAML::Node& at, const std::string& path, const std::string& msg) {
    int l, c;
    markOf(at, l, c);
    if (at.IsDefined() && at.IsNull())
        for (auto& [node, mark] : m_nullKeys)
            if (node.is(at) && mark.line >= 0) {
                l = mark.line + 1;
                c = mark.column + 1;
            }
    errorAt(l, c, path, msg);
}

void Reader::warning(const YAML::Node& at, const std::string& path, const std::string& msg) {
    int l, c;
    markOf(at, l, c);
    errorAt(l, c, path, msg, true);
}

size_t Reader::errorCount() const {
    size_t n = 0;
    for (const SceneError& e : m_errors)
        if (!e.warning) ++n;
    return n;
}

std::string describeNode(const YAML::Node& n) {
    if (!n.IsDefined()) return "nothing";
    switch (n.Type()) {
    case YAML::NodeType::Null:
        return "nothing (null)";
    case YAML::NodeType::Sequence:
        return "a list";
    case YAML::NodeType::Map:
        return "a map";
    case YAML::NodeType::Scalar:
        return "\"" + n.Scalar() + "\"";
    default:
        return "nothing";
    }
}

std::string flowText(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << n;
    return e.c_str();
}

YAML::Node Reader::get(const YAML::Node& map, const std::string& key) {
    if (map.IsMap())
        for (auto it = map.begin(); it != map.end(); ++it)
            if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node Reader::keyNode(const YAML::Node& map, const std::string& key) {
    if (map.IsMap())
        for (auto it = map.begin(); it != map.end(); ++it)
            if (it->first.IsScalar() && it->first.Scalar() == key) return it->first;
    return YAML::Node(YAML::NodeType::Undefined);
}

bool Reader::checkMap(const YAML::Node& node, const std::string& path,
                      const std::vector<std::string>& allowed) {
    if (!node.IsMap()) {
        error(node, path, "expected a map (key: value), got " + describeNode(node));
        return false;
    }
    noteNulls(node);
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
        const YAML::Node k = it->first; // by value: it->first lives in a temporary proxy
        std::string kp = path.empty() ? "" : path + ".";
        if (!k.IsScalar()) {
            error(k, path, "keys must be names, got " + describeNode(k));
            continue;
        }
        const std::string& name = k.Scalar();
        if (!seen.insert(name).second) {
            error(k, kp + name, "duplicate key \"" + name + "\"");
            continue;
        }
        if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
            error(k, kp + name, "unknown key \"" + name + "\"" + didYouMean(name, allowed));
    }
    return true;
}

// Plain (unquoted) scalars only: a quoted "5" is text, not a number.
bool Reader::scalarNumber(const YAML::Node& n, const std::string& path, double& out) {
    if (!n.IsScalar() || n.Tag() == "!") {
        error(n, path, "expected a number, got " + describeNode(n));
        return false;
    }
    std::string s = n.Scalar();
    std::string l = lower(s);
    if (!l.empty() && (l[0] == '+' || l[0] == '-')) l = l.substr(1);
    if (l == ".nan" || l == "nan" || l == ".inf" || l == "inf" || l == "infinity") {
        error(n, path, "expected a finite number, got " + s);
        return false;
    }
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || std::isspace((unsigned char)s[0])) {
        error(n, path, "expected a number, got " + describeNode(n));
        return false;
    }
    if (!std::isfinite(v) || errno == ERANGE) {
        error(n, path, "expected a finite number, got " + s);
        return false;
    }
    out = v;
    return true;
}

bool Reader::readNumber(const YAML::Node& n, const std::string& path, double& out, Range r) {
    double v;
    if (!scalarNumber(n, path, v)) return false;
    if (!r.contains(v)) {
        error(n, path, n.Scalar() + " is out of range: expected " + r.describe());
        return false;
    }
    out = v;
    return true;
}

bool Reader::readFloat(const YAML::Node& n, const std::string& path, float& out, Range r) {
    double v;
    if (!readNumber(n, path, v, r)) return false;
    if (std::abs(v) > 3.0e38) {
        error(n, path, n.Scalar() + " is too large for a single-precision number");
        return false;
    }
    out = float(v);
    return true;
}

bool Reader::readUInt(const YAML::Node& n, const std::string& path, uint64_t& out, uint64_t lo,
                      uint64_t hi) {
    std::string range = "an integer between " + std::to_string(lo) + " and " + std::to_string(hi);
    if (n.IsScalar() && n.Tag() != "!" && !n.Scalar().empty() &&
        std::all_of(n.Scalar().begin(), n.Scalar().end(),
                    [](char c) { return c >= '0' && c <= '9'; })) {
        errno = 0;
        unsigned long long v = std::strtoull(n.Scalar().c_str(), nullptr, 10);
        if (errno == ERANGE || v < lo || v > hi) {
            error(n, path, n.Scalar() + " is out of range: expected " + range);
            return false;
        }
        out = v;
        return true;
    }
    double v;
    if (!scalarNumber(n, path, v)) return false;
    if (v != std::floor(v)) {
        error(n, path, "expected " + range + ", got " + n.Scalar());
        return false;
    }
    if (v < double(lo) || v > double(hi)) {
        error(n, path, n.Scalar() + " is out of range: expected " + range);
        return false;
    }
    out = uint64_t(v);
    return true;
}

bool Reader::readU32(const YAML::Node& n, const std::string& path, uint32_t& out, uint64_t lo,
                     uint64_t hi) {
    uint64_t v;
    if (!readUInt(n, path, v, lo, std::min<uint64_t>(hi, 0xffffffffu))) return false;
    out = uint32_t(v);
    return true;
}

bool Reader::readBool(const YAML::Node& n, const std::string& path, bool& out) {
    if (n.IsScalar() && n.Tag() != "!") {
        std::string l = lower(n.Scalar());
        if (l == "true") return out = true, true;
        if (l == "false") return out = false, true;
    }
    error(n, path, "expected true or false, got " + describeNode(n));
    return false;
}

bool Reader::readString(const YAML::Node& n, const std::string& path, std::string& out) {
    if (!n.IsScalar()) {
        error(n, path, "expected a text value, got " + describeNode(n));
        return false;
    }
    out = n.Scalar();
    return true;
}

bool Reader::readVec3d(const YAML::Node& n, const std::string& path, Vec3d& out, Range r) {
    if (!n.IsSequence() || n.size() != 3) {
        error(n, path,
              "expected a list of 3 numbers [x, y, z], got " +
                  (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describeNode(n)));
        return false;
    }
    Vec3d v;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
        double c = 0;
        ok = readNumber(n[i], path + "[" + std::to_string(i) + "]", c, r) && ok;
        v[i] = c;
    }
    if (ok) out = v;
    return ok;
}

bool Reader::readVec3(const YAML::Node& n, const std::string& path, Vec3f& out, Range r) {
    Vec3d v;
    if (!readVec3d(n, path, v, r)) return false;
    if (std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}) > 3.0e38) {
        error(n, path, "too large for a single-precision number");
        return false;
    }
    out = Vec3f(v);
    return true;
}

bool Reader::readColor(const YAML::Node& n, const std::string& path, Vec3f& out, double maxValue) {
    Range r = Range::closed(0, maxValue);
    if (n.IsScalar()) {
        float g;
        if (!readFloat(n, path, g, r)) return false;
        out = Vec3f(g);
        return true;
    }
    if (!n.IsSequence() || n.size() != 3) {
        error(n, path,
              "expected a colour: [r, g, b] or one grey number, got " +
                  (n.IsSequence() ? "a list of " + std::to_string(n.size()) : describeNode(n)));
        return false;
    }
    return readVec3(n, path, out, r);
}

int Reader::readEnum(const YAML::Node& n, const std::string& path,
                     const std::vector<std::string>& names) {
    if (!n.IsScalar()) {
        error(n, path, "expected one of " + joinList(names) + ", got " + describeNode(n));
        return -1;
    }
    for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == n.Scalar()) return int(i);
    std::string near = nearest(n.Scalar(), names);
    error(n, path,
          "invalid value \"" + n.Scalar() + "\"" +
              (near.empty() ? "; expected one of: " + joinList(names)
                            : " (did you mean \"" + near + "\"?)"));
    return -1;
}

bool Reader::checkSequence(const YAML::Node& n, const std::string& path, bool allowEmpty) {
    if (!n.IsSequence()) {
        error(n, path, "expected a list, got " + describeNode(n));
        return false;
    }
    if (!allowEmpty && n.size() == 0) {
        error(n, path, "empty list");
        return false;
    }
    return true;
}

} // namespace gpm::detail
