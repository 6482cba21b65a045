// The GemCad .asc reader and the stone of a design.
#include "sceneformat/gems/gemcad.h"

#include "sceneformat/gems/convex_polyhedron.h"
#include "sceneformat/gems/cuts.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>

namespace gpm {

std::string DesignError::format(const std::string& file) const {
    if (line <= 0) return file + ": " + message;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
}

namespace asc {

struct AscToken {
    std::string text;
    int column; // 1-based, in bytes of the line as read
};

bool validUtf8(std::string_view s) {
    size_t i = 0;
    while (i < s.size()) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const size_t n = c < 0x80           ? 0
                         : (c >> 5) == 0x6  ? 1
                         : (c >> 4) == 0xE  ? 2
                         : (c >> 3) == 0x1E ? 3
                                            : 9;
        if (n == 9 || i + n >= s.size() + (n == 0 ? 1 : 0)) return false;
        for (size_t k = 1; k <= n; ++k)
            if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return false;
        i += n + 1;
    }
    return true;
}

// Old designs are Latin-1 (tier names, headers with accents): each byte is its code point.
std::string latin1ToUtf8(std::string_view s) {
    std::string out;
    for (char ch : s) {
        const unsigned char c = static_cast<unsigned char>(ch);
        if (c < 0x80) {
            out += ch;
        } else {
            out += char(0xC0 | (c >> 6));
            out += char(0x80 | (c & 0x3F));
        }
    }
    return out;
}

std::vector<AscToken> tokenize(const std::string& line) {
    std::vector<AscToken> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i >= line.size()) break;
        const size_t start = i;
        while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        out.push_back({line.substr(start, i - start), int(start) + 1});
    }
    return out;
}

bool startsNumber(const std::string& t) {
    const char c = t.empty() ? ' ' : t[0];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
}

class DesignReader {
public:
    std::vector<DesignError> errors;

    void error(int line, int column, std::string message) {
        errors.push_back({line, column, std::move(message)});
    }
    // A finite number filling the whole token.
    bool number(const AscToken& t, int line, const char* what, double& out) {
        errno = 0;
        char* end = nullptr;
        const double v = std::strtod(t.text.c_str(), &end);
        if (end != t.text.c_str() + t.text.size() || errno == ERANGE || !std::isfinite(v)) {
            error(line, t.column,
                  std::string(what) + ": \"" + t.text + "\" is not a finite number");
            return false;
        }
        out = v;
        return true;
    }
    bool integer(const AscToken& t, int line, const char* what, long& out) {
        errno = 0;
        char* end = nullptr;
        const long v = std::strtol(t.text.c_str(), &end, 10);
        if (end != t.text.c_str() + t.text.size() || errno == ERANGE || v < INT32_MIN ||
            v > INT32_MAX) {
            error(line, t.column, std::string(what) + ": \"" + t.text + "\" is not a whole number");
            return false;
        }
        out = v;
        return true;
    }
};

// Where each index of a tier was written, for the gear check once the whole file is read.
struct IndexAt {
    size_t tier;
    int index, line, column;
};

// Reads indices, `n NAME` and `G ...` from tokens[from...] into the tier.
void readTierRest(DesignReader& rd, const std::vector<AscToken>& tk, size_t from, int line,
                  const std::string& text, GemCadTier& tier, size_t tierIndex,
                  std::vector<IndexAt>& at) {
    for (size_t i = from; i < tk.size(); ++i) {
        if (tk[i].text == "n") {
            if (i + 1 >= tk.size()) {
                rd.error(line, tk[i].column, "\"n\" must be followed by the tier's name");
                return;
            }
            tier.name = tk[++i].text;
        } else if (tk[i].text == "G") {
            // Instructions run to the end of the line, spaces and all.
            const size_t start = size_t(tk[i].column) + 1;
            std::string rest = start < text.size() ? text.substr(start) : "";
            while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.front())))
                rest.erase(rest.begin());
            tier.instructions += (tier.instructions.empty() ? "" : " ") + rest;
            return;
        } else {
            long v = 0;
            if (!rd.integer(tk[i], line, "gear index", v)) continue;
            tier.indices.push_back(int(v));
            at.push_back({tierIndex, int(v), line, tk[i].column});
        }
    }
}

} // namespace asc

DesignParseResult parseGemCad(std::string_view text) {
    using namespace asc;
    DesignParseResult result;
    DesignReader rd;
    GemCadDesign d;
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    std::vector<IndexAt> indexAt;
    int gearLine = 0;
    bool sawHeader = false;
    int lineNo = 0;
    size_t pos = 0;
    while (pos <= text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view raw = text.substr(pos, end - pos);
        pos = end + 1;
        ++lineNo;
        if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
        const std::string line = validUtf8(raw) ? std::string(raw) : latin1ToUtf8(raw);
        const std::vector<AscToken> tk = tokenize(line);
        if (end == text.size() && tk.empty()) break;
        if (tk.empty()) continue;
        const std::string& key = tk[0].text;
        if (!sawHeader) {
            sawHeader = true;
            if (key.rfind("GemCad", 0) != 0) {
                rd.error(lineNo, tk[0].column,
                         "not a GemCad design: the first line must start with \"GemCad\"");
                break;
            }
            continue;
        }
        auto need = [&](size_t n, const char* what) {
            if (tk.size() >= n) return true;
            rd.error(lineNo, int(line.size()) + 1, std::string(what));
            return false;
        };
        if (key == "g") {
            long teeth = 0;
            double loc = 0;
            gearLine = lineNo;
            if (!need(2, "\"g\" needs the gear's teeth (and optionally its location angle)"))
                continue;
            if (rd.integer(tk[1], lineNo, "gear teeth", teeth)) {
                if (teeth == 0)
                    rd.error(lineNo, tk[1].column, "gear teeth: a gear of 0 teeth has no index");
                else
                    d.gear = int(teeth);
            }
            if (tk.size() >= 3 && rd.number(tk[2], lineNo, "location angle", loc))
                d.locationAngle = loc;
        } else if (key == "y") {
            long folds = 1;
            if (!need(2, "\"y\" needs the symmetry's folds")) continue;
            if (rd.integer(tk[1], lineNo, "symmetry", folds)) {
                if (folds < 1)
                    rd.error(lineNo, tk[1].column, "symmetry: folds must be at least 1");
                else
                    d.symmetry = int(folds);
            }
            d.mirror = tk.size() >= 3 && (tk[2].text == "y" || tk[2].text == "Y");
        } else if (key == "I") {
            double n = 0, disp = 0;
            if (!need(2, "\"I\" needs the refractive index")) continue;
            if (rd.number(tk[1], lineNo, "refractive index", n)) {
                if (n < 1 || n > 5)
                    rd.error(lineNo, tk[1].column, "refractive index: must be within 1..5");
                else
                    d.ior = n;
            }
            if (tk.size() >= 3 && rd.number(tk[2], lineNo, "dispersion", disp)) {
                if (disp < 0 || disp > 1)
                    rd.error(lineNo, tk[2].column, "dispersion: must be within 0..1");
                else
                    d.dispersion = disp;
            }
        } else if (key == "H" || key == "F") {
            const size_t start = size_t(tk[0].column);
            std::string rest = start < line.size() ? line.substr(start) : "";
            while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.front())))
                rest.erase(rest.begin());
            (key == "H" ? d.header : d.footnote).push_back(rest);
        } else if (key == "a") {
            GemCadTier t;
            t.line = lineNo, t.column = tk[0].column;
            if (!need(3, "\"a\" needs the tier's angle and distance")) continue;
            double angle = 0, dist = 0;
            const bool okAngle = rd.number(tk[1], lineNo, "angle", angle);
            const bool okDist = rd.number(tk[2], lineNo, "distance", dist);
            if (okAngle && std::abs(angle) > 90)
                rd.error(lineNo, tk[1].column, "angle: must be within -90..90 degrees");
            if (okDist && !(dist > 0))
                rd.error(lineNo, tk[2].column,
                         "distance: must be > 0 (a facet plane through or behind the centre)");
            t.angle = std::abs(angle);
            // "-0" is the culet side: the sign of the text, not of the number.
            t.below = angle < 0 || (angle == 0 && tk[1].text[0] == '-');
            t.distance = dist;
            d.tiers.push_back(std::move(t));
            readTierRest(rd, tk, 3, lineNo, line, d.tiers.back(), d.tiers.size() - 1, indexAt);
        } else if (startsNumber(key)) {
            if (d.tiers.empty()) {
                rd.error(lineNo, tk[0].column, "a continued tier, but no \"a\" line before it");
                continue;
            }
            readTierRest(rd, tk, 0, lineNo, line, d.tiers.back(), d.tiers.size() - 1, indexAt);
        } else {
            rd.error(lineNo, tk[0].column,
                     "unknown line \"" + key +
                         "\" (expected g, y, I, H, F, a or a continued tier)");
        }
    }
    if (!sawHeader) rd.error(0, 0, "empty design: no \"GemCad\" line");
    const int teeth = std::abs(d.gear);
    for (const IndexAt& a : indexAt)
        if (a.index < 0 || a.index > teeth)
            rd.error(a.line, a.column,
                     "gear index " + std::to_string(a.index) + " is outside the gear (0.." +
                         std::to_string(teeth) + (gearLine ? "" : ", the default gear 96") + ")");
    if (sawHeader && d.tiers.empty() && rd.errors.empty())
        rd.error(0, 0, "the design has no tiers (\"a\" lines)");
    result.errors = std::move(rd.errors);
    if (result.errors.empty()) result.design = std::move(d);
    return result;
}

namespace asc {

std::string tierName(const GemCadDesign& d, size_t t) {
    return d.tiers[t].name.empty() ? "tier " + std::to_string(t + 1) : d.tiers[t].name;
}

// The facet planes in the design's order, with the tier each belongs to.
std::vector<gems::FacetPlane> designPlanes(const GemCadDesign& d, std::vector<size_t>& tierOf,
                                           std::vector<DesignError>& errors) {
    std::vector<gems::FacetPlane> planes;
    const double sign = d.gear < 0 ? -1.0 : 1.0, teeth = std::abs(double(d.gear));
    for (size_t t = 0; t < d.tiers.size(); ++t) {
        const GemCadTier& tier = d.tiers[t];
        std::vector<int> indices = tier.indices;
        if (indices.empty()) {
            if (tier.angle != 0) {
                errors.push_back(
                    {tier.line, tier.column, "tier " + tierName(d, t) + " has no gear indices"});
                continue;
            }
            indices.push_back(0); // a table or culet needs no index
        }
        const double psi = tier.angle * gems::kDeg;
        for (int i : indices) {
            const double phi = (sign * 360.0 * double(i) / teeth + d.locationAngle) * gems::kDeg;
            const Vec3d h(std::sin(phi), 0, std::cos(phi));
            gems::FacetPlane p;
            p.n = h * std::sin(psi) + Vec3d(0, tier.below ? -std::cos(psi) : std::cos(psi), 0);
            p.d = tier.distance;
            p.kind = tierName(d, t);
            p.expectedVertices = 0; // any
            for (size_t q = 0; q < planes.size(); ++q)
                if (length(planes[q].n - p.n) < 1e-9 &&
                    std::abs(planes[q].d - p.d) < 1e-9 * std::max(1.0, p.d)) {
                    const GemCadTier& other = d.tiers[tierOf[q]];
                    errors.push_back(
                        {tier.line, tier.column,
                         "a facet of tier " + tierName(d, t) + " (index " + std::to_string(i) +
                             ") is the same plane as one of tier " + tierName(d, tierOf[q]) +
                             " (line " + std::to_string(other.line) + ")"});
                    break;
                }
            planes.push_back(p);
            tierOf.push_back(t);
        }
    }
    return planes;
}

} // namespace asc

std::vector<DesignError> buildDesign(const GemCadDesign& d, double width, MeshData& mesh) {
    using namespace asc;
    mesh = MeshData{};
    std::vector<DesignError> errors;
    std::vector<size_t> tierOf;
    std::vector<gems::FacetPlane> planes = designPlanes(d, tierOf, errors);
    if (!errors.empty()) return errors;
    bool up = false, down = false;
    double reach = 0;
    for (const gems::FacetPlane& p : planes) {
        up |= p.n.y > 1e-9, down |= p.n.y < -1e-9;
        reach = std::max(reach, p.d);
    }
    if (!up) errors.push_back({0, 0, "no tier above the girdle: the stone is not closed"});
    if (!down) errors.push_back({0, 0, "no tier below the girdle: the stone is not closed"});
    if (!errors.empty()) return errors;
    // A box far outside every plane: any face of it left means the facets leave the stone open.
    const size_t designCount = planes.size();
    const double box = 1000 * reach;
    for (const Vec3d& n : {Vec3d(1, 0, 0), Vec3d(-1, 0, 0), Vec3d(0, 1, 0), Vec3d(0, -1, 0),
                           Vec3d(0, 0, 1), Vec3d(0, 0, -1)})
        planes.push_back({n, box, "bound", 0});
    gems::Polyhedron poly = gems::intersectHalfSpaces(planes, reach);
    size_t faces = 0;
    for (size_t f = 0; f < designCount; ++f) faces += !poly.faces[f].empty();
    for (size_t f = designCount; f < planes.size(); ++f)
        if (!poly.faces[f].empty()) {
            errors.push_back({0, 0,
                              "the facets do not close the stone: it is open at the side (no "
                              "facets around part of the girdle)"});
            return errors;
        }
    if (faces < 4 || poly.vertices.size() < 4) {
        errors.push_back({0, 0, "the facet planes leave nothing: their half-spaces do not meet"});
        return errors;
    }
    std::map<size_t, int> cutAway; // tier -> facets that leave no face
    for (size_t f = 0; f < designCount; ++f)
        if (poly.faces[f].empty()) ++cutAway[tierOf[f]];
    for (auto& [t, n] : cutAway)
        errors.push_back({d.tiers[t].line, d.tiers[t].column,
                          std::to_string(n) + " facet(s) of tier " + tierName(d, t) +
                              " are cut away by the other facets (they leave no face)"});
    if (!errors.empty()) return errors;
    MeshData built = gems::toMesh(planes, poly);
    if (!gems::isClosedOutward(built)) {
        errors.push_back({0, 0,
                          "the stone does not close: its facets leave an open or doubled "
                          "edge (a near-degenerate design)"});
        return errors;
    }
    if (width > 0) {
        float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (const Vec3f& p : built.positions) {
            lo[0] = std::min(lo[0], p.x), hi[0] = std::max(hi[0], p.x);
            lo[1] = std::min(lo[1], p.z), hi[1] = std::max(hi[1], p.z);
        }
        const double w = std::min(hi[0] - lo[0], hi[1] - lo[1]);
        const float s = float(width / w);
        for (Vec3f& p : built.positions) p = p * s;
    }
    mesh = std::move(built);
    return errors;
}

DesignMetrics measureDesign(const GemCadDesign& d, const MeshData& mesh) {
    using asc::tierName;
    DesignMetrics m;
    if (mesh.positions.empty()) return m;
    // Facet ids follow the design's planes (every facet has a face in a built stone).
    std::vector<size_t> tierOfFacet;
    for (size_t t = 0; t < d.tiers.size(); ++t) {
        const size_t n = std::max<size_t>(1, d.tiers[t].indices.size());
        tierOfFacet.insert(tierOfFacet.end(), n, t);
        m.facetsByTier.push_back({tierName(d, t), int(n)});
    }
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const Vec3f& p : mesh.positions)
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
    m.width = std::min(hi[0] - lo[0], hi[2] - lo[2]);
    m.length = std::max(hi[0] - lo[0], hi[2] - lo[2]);
    // The girdle: the girdle tiers' vertices (angle 90); without one, the widest point's height.
    double gTop = -INFINITY, gBottom = INFINITY;
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        const uint32_t f = mesh.facetIds[i];
        if (f >= tierOfFacet.size() || d.tiers[tierOfFacet[f]].angle != 90) continue;
        for (uint32_t v : mesh.triangles[i]) {
            gTop = std::max(gTop, double(mesh.positions[v].y));
            gBottom = std::min(gBottom, double(mesh.positions[v].y));
        }
    }
    if (!(gTop >= gBottom)) {
        double far = -1;
        for (const Vec3f& p : mesh.positions)
            if (const double r = double(p.x) * p.x + double(p.z) * p.z; r > far)
                far = r, gTop = gBottom = p.y;
    }
    const double w = m.width > 0 ? m.width : 1;
    m.crownHeight = (hi[1] - gTop) / w;
    m.pavilionDepth = (gBottom - lo[1]) / w;
    m.totalDepth = (hi[1] - lo[1]) / w;
    double v6 = 0;
    for (auto& t : mesh.triangles)
        v6 += dot(Vec3d(mesh.positions[t[0]]),
                  cross(Vec3d(mesh.positions[t[1]]), Vec3d(mesh.positions[t[2]])));
    m.volume = v6 / 6;
    return m;
}

} // namespace gpm
