// Internal to sceneformat: typed, range-checked reads of yaml-cpp nodes that record located errors
// (never include outside sceneformat/*.cpp; it pulls in yaml-cpp).
#pragma once

#include "sceneformat/parser.h"

#include <yaml-cpp/yaml.h>

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace gpm::detail {

// Levenshtein distance, for "did you mean".
size_t editDistance(const std::string& a, const std::string& b);
// The nearest candidate if it is a plausible typo of `word`, else "".
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);
// " (did you mean \"x\"?)" or "" / "; expected one of a, b, c".
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);
std::string joinList(const std::vector<std::string>& items);

// A numeric range; bounds are inclusive unless the *Open flag is set.
struct Range {
    double lo = -1e300, hi = 1e300;
    bool loOpen = false, hiOpen = false;
    static Range any() { return {}; }
    static Range atLeast(double lo) { return {lo, 1e300, false, false}; }
    static Range above(double lo) { return {lo, 1e300, true, false}; }
    static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
    bool contains(double v) const {
        return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
    }
    std::string describe() const;
};

// The parse state of one file: its name and the collected errors.
class Reader {
public:
    Reader(std::string file, std::vector<SceneError>& errors)
        : m_file(std::move(file)), m_errors(errors) {}

    const std::string& file() const { return m_file; }
    void error(const YAML::Node& at, const std::string& path, const std::string& msg);
    void warning(const YAML::Node& at, const std::string& path, const std::string& msg);
    void errorAt(int line, int column, const std::string& path, const std::string& msg,
                 bool warn = false);
    // An error located in another file the scene reads (a GemCad design).
    void errorIn(const std::string& file, int line, int column, const std::string& path,
                 const std::string& msg);
    size_t errorCount() const;

    // Checks that `node` is a map whose keys are all in `allowed` (unknown keys, duplicates and
    // non-string keys are errors). Returns false when `node` is not a map.
    bool checkMap(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string>& allowed);
    // Remembers the keys of empty values (`key:` with nothing after it): yaml-cpp places such a
    // null at the next token, so errors about it are reported at the key instead.
    void noteNulls(const YAML::Node& map);
    // The key's node inside a map (first occurrence), or an undefined node.
    static YAML::Node get(const YAML::Node& map, const std::string& key);
    static YAML::Node keyNode(const YAML::Node& map, const std::string& key);

    // Typed reads: return false (after recording an error) when the node is unusable; `out` is
    // then left unchanged.
    bool readNumber(const YAML::Node& n, const std::string& path, double& out,
                    Range r = Range::any());
    bool readFloat(const YAML::Node& n, const std::string& path, float& out,
                   Range r = Range::any());
    bool readUInt(const YAML::Node& n, const std::string& path, uint64_t& out, uint64_t lo,
                  uint64_t hi);
    bool readU32(const YAML::Node& n, const std::string& path, uint32_t& out, uint64_t lo,
                 uint64_t hi);
    bool readBool(const YAML::Node& n, const std::string& path, bool& out);
    bool readString(const YAML::Node& n, const std::string& path, std::string& out);
    bool readVec3(const YAML::Node& n, const std::string& path, Vec3f& out, Range r = Range::any());
    bool readVec3d(const YAML::Node& n, const std::string& path, Vec3d& out,
                   Range r = Range::any());
    // [r, g, b] or one grey number, each non-negative (and ≤ maxValue).
    bool readColor(const YAML::Node& n, const std::string& path, Vec3f& out,
                   double maxValue = 1e300);
    // One of `names`; returns the index or -1.
    int readEnum(const YAML::Node& n, const std::string& path,
                 const std::vector<std::string>& names);
    // A non-empty sequence; false (error) otherwise.
    bool checkSequence(const YAML::Node& n, const std::string& path, bool allowEmpty = false);

private:
    bool scalarNumber(const YAML::Node& n, const std::string& path, double& out);
    std::string m_file;
    std::vector<SceneError>& m_errors;
    std::vector<std::pair<YAML::Node, YAML::Mark>> m_nullKeys;
};

// Rebinds `v` to `n`. (yaml-cpp's `v = n` on a bound node overwrites the node `v` refers to, in
// place: never use it to step through a tree.)
inline const YAML::Node& rebind(YAML::Node& v, const YAML::Node& n) {
    v.reset(n);
    return v;
}

std::string describeNode(const YAML::Node& n); // "a map", "the text \"abc\"", ...
std::string flowText(const YAML::Node& n);     // compact one-line YAML of a node

} // namespace gpm::detail
