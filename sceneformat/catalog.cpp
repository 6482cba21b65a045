// Catalog files: a base scene plus a matrix of overrides, expanded into validated items. Errors
// caused by an override are reported at the override in the catalog file.
#include "core/files.h"
#include "sceneformat/paths.h"
#include "sceneformat/scene_parse.h"

#include <cctype>
#include <filesystem>
#include <set>

namespace gpm {
namespace fs = std::filesystem;
using namespace detail;

namespace {

constexpr size_t kMaxItems = 10000;
constexpr size_t kMaxNameLength = 160;

struct Override {
    std::string key;                // as written: "stone.cut"
    YAML::Node keyNode;             // location of the key
    std::vector<YAML::Node> values; // matrix: the list; set: one value
    YAML::Node valuesNode;
    bool inMatrix = false;
    // Resolved target in the base tree: path segments, "#N" is a sequence index.
    std::vector<std::string> segs;
    std::string scenePath; // error path prefix in the scene: "objects[0].cut"
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    size_t start = 0;
    while (true) {
        size_t p = s.find(sep, start);
        out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
        if (p == std::string::npos) break;
        start = p + 1;
    }
    return out;
}

// Maps an override key onto the base scene tree; false (with an error) when it names nothing.
bool resolveOverride(Override& ov, const YAML::Node& base, Reader& rd) {
    std::vector<std::string> parts = split(ov.key, '.');
    for (auto& p : parts)
        if (p.empty()) {
            rd.error(ov.keyNode, ov.key, "malformed override key (empty part between dots)");
            return false;
        }
    const std::string& head = parts[0];
    if (head == "render" || head == "camera") {
        if (parts.size() < 2) {
            rd.error(ov.keyNode, ov.key,
                     "override a key inside " + head + " (e.g. " + head +
                         (head == "render" ? ".spp" : ".fov") + ")");
            return false;
        }
        ov.segs = parts;
        ov.scenePath = ov.key;
        return true;
    }
    if (head == "materials") {
        if (parts.size() < 3) {
            rd.error(ov.keyNode, ov.key, "expected materials.NAME.KEY");
            return false;
        }
        YAML::Node mats = Reader::get(base, "materials");
        std::vector<std::string> names;
        if (mats.IsMap())
            for (auto it = mats.begin(); it != mats.end(); ++it)
                if (it->first.IsScalar()) names.push_back(it->first.Scalar());
        if (std::find(names.begin(), names.end(), parts[1]) == names.end()) {
            rd.error(ov.keyNode, ov.key,
                     "the base scene has no material \"" + parts[1] + "\"" +
                         didYouMean(parts[1], names));
            return false;
        }
        ov.segs = parts;
        ov.scenePath = ov.key;
        return true;
    }
    YAML::Node objs = Reader::get(base, "objects");
    std::vector<std::string> ids;
    int found = -1;
    if (objs.IsSequence())
        for (size_t i = 0; i < objs.size(); ++i) {
            YAML::Node id = Reader::get(objs[i], "id");
            if (id.IsDefined() && id.IsScalar()) {
                ids.push_back(id.Scalar());
                if (id.Scalar() == head && found < 0) found = int(i);
            }
        }
    if (found < 0) {
        rd.error(ov.keyNode, ov.key,
                 "no object with id \"" + head + "\" in the base scene" +
                     (ids.empty() ? " (it has no object ids; overrides use ID.KEY, render.*, "
                                    "camera.*, materials.NAME.*)"
                                  : didYouMean(head, ids)));
        return false;
    }
    if (parts.size() < 2) {
        rd.error(ov.keyNode, ov.key, "expected ID.KEY (e.g. " + head + ".material)");
        return false;
    }
    ov.segs = {"objects", "#" + std::to_string(found)};
    ov.segs.insert(ov.segs.end(), parts.begin() + 1, parts.end());
    ov.scenePath = "objects[" + std::to_string(found) + "]";
    for (size_t i = 1; i < parts.size(); ++i) ov.scenePath += "." + parts[i];
    return true;
}

// Sets the value at `segs`, creating maps on the way; false if a non-map is in the way.
bool applyOverride(YAML::Node root, const std::vector<std::string>& segs, const YAML::Node& value) {
    YAML::Node node = root;
    for (size_t i = 0; i + 1 < segs.size(); ++i) {
        const std::string& s = segs[i];
        if (s[0] == '#') {
            size_t k = std::stoul(s.substr(1));
            if (!node.IsSequence() || k >= node.size()) return false;
            YAML::Node elem = node[k];
            if (!elem.IsMap()) return false;
            node.reset(elem);
            continue;
        }
        YAML::Node child = Reader::get(node, s);
        if (!child.IsDefined() || child.IsNull()) {
            node[s] = YAML::Node(YAML::NodeType::Map);
            child.reset(Reader::get(node, s));
        }
        bool nextIsIndex = segs[i + 1][0] == '#';
        if (nextIsIndex ? !child.IsSequence() : !child.IsMap()) return false;
        node.reset(child);
    }
    // Replace the first occurrence in place (keeps key order and duplicates' diagnostics).
    for (auto it = node.begin(); it != node.end(); ++it)
        if (it->first.IsScalar() && it->first.Scalar() == segs.back()) {
            it->second = YAML::Clone(value);
            return true;
        }
    node[segs.back()] = YAML::Clone(value);
    return true;
}

// Letters, digits and . _ = - kept, runs of anything else one '-', no leading dot (never hidden).
std::string sanitize(const std::string& s) {
    std::string out;
    for (char c : s) {
        bool ok = std::isalnum((unsigned char)c) || c == '.' || c == '_' || c == '=' || c == '-';
        out += ok ? c : '-';
    }
    // Collapse runs of '-' left by brackets and spaces.
    std::string r;
    for (char c : out)
        if (!(c == '-' && !r.empty() && r.back() == '-')) r += c;
    while (!r.empty() && r.back() == '-') r.pop_back();
    while (!r.empty() && (r.front() == '-' || r.front() == '.')) r.erase(r.begin());
    return r;
}

// Gives later duplicates "-2", "-3", ... (in expansion order, skipping any name another item has
// by itself), so every item's files have their own name and a catalog read again is named alike.
void makeNamesUnique(std::vector<CatalogItem>& items) {
    std::set<std::string> natural, taken;
    for (const CatalogItem& item : items) natural.insert(item.name);
    for (CatalogItem& item : items) {
        std::string name = item.name;
        for (int n = 2; taken.count(name) || (name != item.name && natural.count(name)); ++n)
            name = item.name + "-" + std::to_string(n);
        taken.insert(name);
        item.name = item.scene.name = name;
    }
}

// Same source parameters and transform give the same world-space mesh.
bool sameGeometry(const ObjectDesc& a, const ObjectDesc& b) {
    return a.type == b.type && a.transform.m == b.transform.m && a.gem == b.gem &&
           a.resolvedFile == b.resolvedFile && a.quad == b.quad && a.center == b.center &&
           a.radius == b.radius && a.subdivisions == b.subdivisions && a.boxMin == b.boxMin &&
           a.boxMax == b.boxMax;
}

// Items share identical meshes (a catalog over materials repeats every mesh in every item).
void shareMeshes(std::vector<CatalogItem>& items) {
    std::vector<const ObjectDesc*> seen;
    for (CatalogItem& item : items)
        for (ObjectDesc& o : item.scene.objects) {
            if (!o.mesh) continue;
            bool shared = false;
            for (const ObjectDesc* p : seen)
                if (sameGeometry(*p, o)) {
                    o.mesh = p->mesh;
                    shared = true;
                    break;
                }
            if (!shared) seen.push_back(&o);
        }
}

bool underPath(const std::string& path, const std::string& prefix) {
    if (path.compare(0, prefix.size(), prefix) != 0) return false;
    return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

} // namespace

std::string catalogValueName(const std::string& key, const std::string& value) {
    std::string word = sanitize(value);
    const bool isBool = word == "true" || word == "false" || word == "yes" || word == "no" ||
                        word == "on" || word == "off";
    if (!word.empty() && std::isalpha(static_cast<unsigned char>(word[0])) && !isBool) return word;
    // A number or a flag says nothing alone: the key's last part names it ("spp=16").
    std::string leaf = sanitize(key.substr(key.rfind('.') + 1));
    return word.empty() ? leaf : leaf + "=" + word;
}

CatalogParseResult parseCatalogText(const std::string& text, const std::string& virtualName,
                                    const std::string& baseDir, const ParseOptions& options) {
    CatalogParseResult res;
    Reader rd(virtualName, res.errors);
    YAML::Node root;
    if (!loadYaml(text, rd, root)) return res;
    if (!rd.checkMap(root, "", {"version", "catalog", "base", "matrix", "set"})) return res;
    YAML::Node v;
    if (rebind(v, Reader::get(root, "version")).IsDefined()) {
        uint64_t ver = 0;
        if (rd.readUInt(v, "version", ver, 0, 1000000) && ver != 1)
            rd.error(v, "version",
                     "unsupported version " + v.Scalar() + " (this gpm reads version 1)");
    }
    v.reset(Reader::get(root, "catalog"));
    if (!v.IsDefined())
        rd.errorAt(1, 1, "catalog", "missing required key \"catalog\" (its name)");
    else if (rd.readString(v, "catalog", res.name) && sanitize(res.name).empty())
        rd.error(v, "catalog", "the catalog name must contain letters or digits");
    YAML::Node baseNode = Reader::get(root, "base");
    std::string baseWritten, basePath, baseDisplay, baseText;
    YAML::Node baseRoot;
    bool baseOk = false;
    if (!baseNode.IsDefined()) {
        rd.errorAt(1, 1, "base", "missing required key \"base\" (the scene file to vary)");
    } else if (rd.readString(baseNode, "base", baseWritten)) {
        res.base = baseWritten;
        std::string why;
        auto resolved = resolveScenePath(baseWritten, baseDir, options.allowedPaths, why);
        if (!resolved) {
            rd.error(baseNode, "base", why);
        } else if (!readFile(*resolved, baseText)) {
            rd.error(baseNode, "base", "base scene not found: " + baseWritten);
        } else {
            basePath = *resolved;
            baseDisplay = fs::path(baseWritten).is_absolute()
                              ? baseWritten
                              : (fs::path(baseDir) / baseWritten).lexically_normal().string();
            Reader brd(baseDisplay, res.errors);
            if (loadYaml(baseText, brd, baseRoot)) {
                if (Reader::get(baseRoot, "catalog").IsDefined())
                    rd.error(baseNode, "base", "the base must be a scene file, not a catalog");
                else
                    baseOk = true;
            }
        }
    }
    std::vector<Override> overrides;
    std::set<std::string> seen;
    YAML::Node matrix = Reader::get(root, "matrix"), set = Reader::get(root, "set");
    auto collect = [&](const YAML::Node& m, const std::string& section, bool inMatrix) {
        if (!m.IsDefined()) return;
        if (!m.IsMap()) {
            rd.error(m, section, "expected a map of override key: value, got " + describeNode(m));
            return;
        }
        for (auto it = m.begin(); it != m.end(); ++it) {
            Override ov;
            ov.keyNode.reset(it->first);
            ov.inMatrix = inMatrix;
            ov.valuesNode.reset(it->second);
            if (!it->first.IsScalar()) {
                rd.error(it->first, section, "override keys must be text");
                continue;
            }
            ov.key = it->first.Scalar();
            std::string path = section + "." + ov.key;
            if (!seen.insert(ov.key).second) {
                rd.error(it->first, path, "\"" + ov.key + "\" is overridden twice");
                continue;
            }
            if (inMatrix) {
                if (!rd.checkSequence(it->second, path)) continue;
                for (size_t i = 0; i < it->second.size(); ++i) ov.values.push_back(it->second[i]);
            } else {
                ov.values.push_back(it->second);
            }
            overrides.push_back(ov);
        }
    };
    collect(set, "set", false);
    collect(matrix, "matrix", true);
    if (!matrix.IsDefined() && !set.IsDefined())
        rd.errorAt(1, 1, "matrix", "a catalog needs \"matrix\" or \"set\" overrides");
    // Overrides that name nothing are reported and left out, so the items still show every
    // other error.
    if (baseOk) {
        std::vector<Override> resolved;
        for (Override& ov : overrides)
            if (resolveOverride(ov, baseRoot, rd)) resolved.push_back(ov);
        overrides.swap(resolved);
    }
    size_t count = 1;
    for (const Override& ov : overrides)
        if (ov.inMatrix)
            count = std::min(count * std::max<size_t>(ov.values.size(), 1), kMaxItems + 1);
    if (count > kMaxItems)
        rd.error(matrix, "matrix",
                 "the matrix expands to more than " + std::to_string(kMaxItems) + " items");
    if (!baseOk || count > kMaxItems) {
        sortErrors(res.errors);
        return res;
    }

    std::vector<const Override*> mx;
    for (const Override& ov : overrides)
        if (ov.inMatrix) mx.push_back(&ov);
    std::set<std::string> reported;
    std::vector<SceneError> itemErrors;
    std::string baseSceneDir = fs::path(basePath).parent_path().string();
    std::vector<size_t> idx(mx.size(), 0);
    for (size_t item = 0; item < count; ++item) {
        // Re-read the base for each item (YAML::Clone drops the marks that locate errors).
        YAML::Node tree = YAML::Load(baseText);
        CatalogItem ci;
        struct Reloc {
            std::string prefix, key;
            YAML::Node at;
        };
        std::vector<Reloc> relocs;
        bool applied = true;
        auto apply = [&](const Override& ov, const YAML::Node& value) {
            if (!applyOverride(tree, ov.segs, value)) {
                rd.error(ov.keyNode, ov.key,
                         "cannot set \"" + ov.key +
                             "\": a part of it is not a map in the base scene");
                applied = false;
            }
            relocs.push_back({ov.scenePath, ov.key, value});
            ci.overrides.push_back({ov.key, flowText(value)});
        };
        for (const Override& ov : overrides)
            if (!ov.inMatrix) apply(ov, ov.values[0]);
        for (size_t k = 0; k < mx.size(); ++k) {
            const YAML::Node& value = mx[k]->values[idx[k]];
            apply(*mx[k], value);
            ci.matrix.push_back({mx[k]->key, flowText(value)});
            ci.name += (ci.name.empty() ? "" : "-") + catalogValueName(mx[k]->key, flowText(value));
        }
        // Without a matrix the one item is the catalog; long names are cut (file names have a
        // limit) and made unique below.
        if (ci.name.empty()) ci.name = sanitize(res.name);
        if (ci.name.size() > kMaxNameLength) ci.name = sanitize(ci.name.substr(0, kMaxNameLength));
        if (!applied) break;
        std::vector<SceneError> errs;
        Reader ird(baseDisplay, errs);
        SceneDesc sc;
        bool ok = buildScene(tree, ird, baseSceneDir, options, sc);
        for (SceneError e : errs) {
            for (const Reloc& r : relocs)
                if (underPath(e.path, r.prefix)) {
                    YAML::Mark m;
                    try {
                        m = r.at.Mark();
                    } catch (...) {
                    }
                    e.file = virtualName;
                    e.line = m.line >= 0 ? m.line + 1 : 0;
                    e.column = m.line >= 0 ? m.column + 1 : 0;
                    e.message += " (override " + r.key + " in item " + ci.name + ")";
                    e.path = r.key;
                    break;
                }
            std::string dedupe = e.file + ":" + std::to_string(e.line) + ":" +
                                 std::to_string(e.column) + e.path +
                                 e.message.substr(0, e.message.find(" (override "));
            if (reported.insert(dedupe).second) itemErrors.push_back(e);
        }
        if (ok) {
            sc.sourceFile = basePath;
            sc.name = ci.name;
            ci.scene = std::move(sc);
            res.items.push_back(std::move(ci));
        }
        // Next combination, last matrix key fastest.
        for (size_t k = mx.size(); k-- > 0;) {
            if (++idx[k] < mx[k]->values.size()) break;
            idx[k] = 0;
        }
    }
    res.errors.insert(res.errors.end(), itemErrors.begin(), itemErrors.end());
    std::stable_sort(
        res.errors.begin(), res.errors.end(), [&](const SceneError& a, const SceneError& b) {
            auto key = [&](const SceneError& e) {
                return std::make_tuple(e.file == virtualName ? 0 : 1, e.file, e.line, e.column);
            };
            return key(a) < key(b);
        });
    if (res.hasErrors()) res.items.clear();
    makeNamesUnique(res.items);
    shareMeshes(res.items);
    return res;
}

CatalogParseResult parseCatalogFile(const std::string& path, const ParseOptions& options) {
    std::string text;
    if (!readFile(path, text)) {
        CatalogParseResult res;
        SceneError e;
        e.file = path;
        e.message = "cannot read the catalog file";
        res.errors.push_back(e);
        return res;
    }
    std::string dir = fs::path(path).parent_path().string();
    return parseCatalogText(text, path, dir.empty() ? "." : dir, options);
}

bool isCatalogFile(const std::string& path) {
    std::string text;
    if (!readFile(path, text)) return false;
    try {
        YAML::Node root = YAML::Load(text);
        return root.IsMap() && Reader::get(root, "catalog").IsDefined();
    } catch (const YAML::Exception&) {
        return false;
    }
}

} // namespace gpm
