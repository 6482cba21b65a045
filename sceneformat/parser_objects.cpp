// objects: [...] to ObjectDescs: gems (sceneformat/gems), mesh files, quads, spheres and boxes,
// with transforms applied so every MeshData is in world space.
#include "core/files.h"
#include "sceneformat/gems/gem.h"
#include "sceneformat/gems/gemcad.h"
#include "sceneformat/mesh_load.h"
#include "sceneformat/paths.h"
#include "sceneformat/primitives.h"
#include "sceneformat/scene_parse.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace gpm::detail {
namespace {

const std::vector<std::string> kObjectTypes = {"gem", "mesh", "quad", "sphere", "box"};
// In GemCut's order (a cut is read as its index here).
const std::vector<std::string> kCuts = {"brilliant", "emerald", "pear",     "oval",
                                        "marquise",  "cushion", "princess", "heart"};
const std::vector<std::string> kCommonKeys = {"id", "type", "material", "transform"};
const std::vector<std::string> kProportionKeys = {
    "table", "crown_angle", "pavilion_angle", "girdle", "star", "lower_half", "culet", "corner"};

std::vector<std::string> keysFor(ObjectType t) {
    std::vector<std::string> k = kCommonKeys;
    switch (t) {
    case ObjectType::Gem:
        k.insert(k.end(), {"cut", "diameter", "ratio", "proportions", "girdle_facets", "design"});
        break;
    case ObjectType::Mesh:
        k.push_back("file");
        break;
    case ObjectType::Quad:
        k.push_back("vertices");
        break;
    case ObjectType::Sphere:
        k.insert(k.end(), {"center", "radius", "subdivisions"});
        break;
    case ObjectType::Box:
        k.insert(k.end(), {"min", "max"});
        break;
    }
    return k;
}

std::vector<std::string> allObjectKeys() {
    std::vector<std::string> all;
    for (int t = 0; t < 5; ++t)
        for (auto& k : keysFor(ObjectType(t)))
            if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    return all;
}

std::string vecText(const Vec3d& v) {
    return "[" + fmtNum(v.x) + ", " + fmtNum(v.y) + ", " + fmtNum(v.z) + "]";
}

// transform: [{translate: ...}, {scale: ...}, {rotate: {axis, degrees}}, {matrix: [16]}]
bool parseTransform(const YAML::Node& n, const std::string& path, Reader& rd, Mat4& out,
                    std::vector<std::string>& text) {
    if (!rd.checkSequence(n, path)) return false;
    static const std::vector<std::string> ops = {"translate", "scale", "rotate", "matrix"};
    Mat4 m;
    bool ok = true;
    for (size_t i = 0; i < n.size(); ++i) {
        std::string p = path + "[" + std::to_string(i) + "]";
        const YAML::Node& e = n[i];
        if (!e.IsMap() || e.size() != 1) {
            rd.error(e, p,
                     "each transform step is a map with one key (translate, scale, rotate "
                     "or matrix), got " +
                         describeNode(e));
            ok = false;
            continue;
        }
        if (!rd.checkMap(e, p, ops)) {
            ok = false;
            continue;
        }
        std::string op = e.begin()->first.Scalar();
        if (std::find(ops.begin(), ops.end(), op) == ops.end()) {
            ok = false; // reported by checkMap
            continue;
        }
        const YAML::Node v = e.begin()->second; // by value: ->second lives in a temporary proxy
        p += "." + op;
        Mat4 step;
        if (op == "translate") {
            Vec3d t;
            if (!rd.readVec3d(v, p, t)) {
                ok = false;
                continue;
            }
            step = Mat4::translate(t);
            text.push_back("{translate: " + vecText(t) + "}");
        } else if (op == "scale") {
            Vec3d s;
            if (v.IsScalar()) {
                double k = 0;
                if (!rd.readNumber(v, p, k)) {
                    ok = false;
                    continue;
                }
                s = Vec3d(k);
            } else if (!rd.readVec3d(v, p, s)) {
                ok = false;
                continue;
            }
            if (s.x == 0 || s.y == 0 || s.z == 0) {
                rd.error(v, p, "a scale of 0 flattens the object");
                ok = false;
                continue;
            }
            step = Mat4::scale(s);
            text.push_back("{scale: " + vecText(s) + "}");
        } else if (op == "rotate") {
            if (!rd.checkMap(v, p, {"axis", "degrees"})) {
                ok = false;
                continue;
            }
            YAML::Node ax = Reader::get(v, "axis"), dg = Reader::get(v, "degrees");
            if (!ax.IsDefined() || !dg.IsDefined()) {
                rd.error(v, p, "rotate needs both \"axis\" and \"degrees\"");
                ok = false;
                continue;
            }
            Vec3d a;
            double deg = 0;
            bool good = rd.readVec3d(ax, p + ".axis", a);
            good = rd.readNumber(dg, p + ".degrees", deg) && good;
            if (good && length(a) <= 0) {
                rd.error(ax, p + ".axis", "the rotation axis must not be zero");
                good = false;
            }
            if (!good) {
                ok = false;
                continue;
            }
            step = Mat4::rotate(a, deg);
            text.push_back("{rotate: {axis: " + vecText(a) + ", degrees: " + fmtNum(deg) + "}}");
        } else {
            if (!v.IsSequence() || v.size() != 16) {
                rd.error(v, p,
                         "expected 16 numbers (row-major 4x4), got " +
                             (v.IsSequence() ? "a list of " + std::to_string(v.size())
                                             : describeNode(v)));
                ok = false;
                continue;
            }
            bool good = true;
            std::string t = "{matrix: [";
            for (int k = 0; k < 16; ++k) {
                good = rd.readNumber(v[k], p + "[" + std::to_string(k) + "]", step.m[k]) && good;
                t += (k ? ", " : "") + fmtNum(step.m[k]);
            }
            if (!good) {
                ok = false;
                continue;
            }
            if (step.m[12] != 0 || step.m[13] != 0 || step.m[14] != 0 || step.m[15] != 1) {
                rd.error(v, p, "the last row must be 0, 0, 0, 1 (affine transforms only)");
                ok = false;
                continue;
            }
            if (std::abs(step.det3()) < 1e-12) {
                rd.error(v, p, "the matrix is singular (determinant 0)");
                ok = false;
                continue;
            }
            text.push_back(t + "]}");
        }
        m = step * m; // list order: the first step is applied first
    }
    if (ok && std::abs(m.det3()) < 1e-12) {
        rd.error(n, path, "the combined transform is singular");
        ok = false;
    }
    if (ok) out = m;
    return ok;
}

// Locates a checkGem message "proportions.pavilion_angle: ..." at that key when present.
void reportGemProblem(const YAML::Node& obj, const std::string& path, const std::string& msg,
                      Reader& rd) {
    size_t colon = msg.find(": ");
    std::string key = colon == std::string::npos ? "" : msg.substr(0, colon);
    bool isKey = !key.empty() && key.find(' ') == std::string::npos;
    if (isKey) {
        YAML::Node at = obj;
        size_t start = 0;
        while (start <= key.size()) {
            size_t dot = key.find('.', start);
            std::string seg =
                key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
            YAML::Node next = Reader::get(at, seg);
            if (!next.IsDefined()) break;
            at.reset(next);
            if (dot == std::string::npos) break;
            start = dot + 1;
        }
        rd.error(at, path + "." + key, msg.substr(colon + 2));
    } else {
        rd.error(obj, path, msg);
    }
}

void parseGem(const YAML::Node& n, const std::string& path, Reader& rd, ObjectDesc& o) {
    GemDesc& g = o.gem;
    YAML::Node v;
    if (rebind(v, Reader::get(n, "design")).IsDefined()) {
        // A design file gives the facets; only its size may be set here.
        rd.readString(v, path + ".design", g.design);
        for (const char* key : {"cut", "ratio", "proportions", "girdle_facets"})
            if (YAML::Node k = Reader::get(n, key); k.IsDefined())
                rd.error(k, path + "." + key,
                         std::string("\"") + key +
                             "\" does not apply to a design (its .asc file gives the facets)");
        g.diameter = 0;
        if (rebind(v, Reader::get(n, "diameter")).IsDefined())
            rd.readFloat(v, path + ".diameter", g.diameter, {0, 1e6, true, false});
        return;
    }
    if (rebind(v, Reader::get(n, "cut")).IsDefined()) {
        int c = rd.readEnum(v, path + ".cut", kCuts);
        if (c >= 0) g.cut = GemCut(c);
    }
    // Proportions and ratio default to the ideal cut of the chosen shape.
    g.proportions = defaultProportions(g.cut);
    g.ratio = defaultRatio(g.cut);
    if (rebind(v, Reader::get(n, "diameter")).IsDefined())
        rd.readFloat(v, path + ".diameter", g.diameter, {0, 1e6, true, false});
    if (rebind(v, Reader::get(n, "ratio")).IsDefined())
        rd.readFloat(v, path + ".ratio", g.ratio, {0, 100, true, false});
    if (rebind(v, Reader::get(n, "girdle_facets")).IsDefined())
        rd.readU32(v, path + ".girdle_facets", g.girdleFacets, 0, 1024);
    if (rebind(v, Reader::get(n, "proportions")).IsDefined() &&
        rd.checkMap(v, path + ".proportions", kProportionKeys)) {
        GemProportions& p = g.proportions;
        std::pair<const char*, float*> fields[] = {{"table", &p.table},
                                                   {"crown_angle", &p.crownAngle},
                                                   {"pavilion_angle", &p.pavilionAngle},
                                                   {"girdle", &p.girdle},
                                                   {"star", &p.star},
                                                   {"lower_half", &p.lowerHalf},
                                                   {"culet", &p.culet},
                                                   {"corner", &p.corner}};
        for (auto& [key, dst] : fields) {
            YAML::Node f = Reader::get(v, key);
            if (f.IsDefined()) rd.readFloat(f, path + ".proportions." + key, *dst);
        }
    }
}

// A gem object's GemCad design: the path rules, then the design's own errors at their place in
// the .asc file (file:line:column), or the stone.
bool loadDesign(const YAML::Node& at, const std::string& path, const std::string& baseDir,
                const ParseOptions& options, Reader& rd, GemDesc& g, MeshData& mesh) {
    std::string why;
    auto resolved = resolveScenePath(g.design, baseDir, options.allowedPaths, why);
    if (!resolved) {
        rd.error(at, path, why);
        return false;
    }
    g.resolvedDesign = *resolved;
    std::string text;
    if (!readFile(g.resolvedDesign, text)) {
        rd.error(at, path, "design file not found: " + g.design);
        return false;
    }
    // Read and cut even when only checking: a design's errors are the scene's.
    DesignParseResult r = parseGemCad(text);
    if (r.ok()) {
        g.designIor = r.design->ior, g.designDispersion = r.design->dispersion;
        r.errors = buildDesign(*r.design, g.diameter, mesh);
    }
    for (const DesignError& e : r.errors) {
        if (e.line > 0)
            rd.errorIn(g.design, e.line, e.column, path, e.message);
        else
            rd.error(at, path, g.design + ": " + e.message);
    }
    return r.errors.empty() && options.buildMeshes;
}

} // namespace

void parseObjects(const YAML::Node& list, Reader& rd, const std::string& baseDir,
                  const ParseOptions& options, SceneDesc& s) {
    static const std::vector<std::string> all = allObjectKeys();
    std::map<std::string, int> ids; // id -> line of first use
    std::vector<std::string> materialNames;
    for (auto& m : s.materials) materialNames.push_back(m.name);
    for (size_t i = 0; i < list.size(); ++i) {
        const YAML::Node& n = list[i];
        std::string path = "objects[" + std::to_string(i) + "]";
        if (!n.IsMap()) {
            rd.error(n, path, "expected a map {type: ..., material: ...}, got " + describeNode(n));
            continue;
        }
        size_t before = rd.errorCount();
        ObjectDesc o;
        YAML::Node tn = Reader::get(n, "type");
        int t = -1;
        if (!tn.IsDefined())
            rd.error(n, path + ".type",
                     "missing required key \"type\" (" + joinList(kObjectTypes) + ")");
        else
            t = rd.readEnum(tn, path + ".type", kObjectTypes);
        if (t < 0) {
            rd.checkMap(n, path, all);
            continue;
        }
        o.type = ObjectType(t);
        // Keys of another object type "do not apply"; others are unknown.
        checkTypedKeys(n, path, rd, keysFor(o.type), all, kObjectTypes[t] + " objects");
        YAML::Node v;
        if (rebind(v, Reader::get(n, "id")).IsDefined() && rd.readString(v, path + ".id", o.id)) {
            bool valid = !o.id.empty() && !std::isdigit((unsigned char)o.id[0]);
            for (char c : o.id)
                if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-')) valid = false;
            if (!valid)
                rd.error(v, path + ".id",
                         "invalid id \"" + o.id +
                             "\" (letters, digits, \"_\", \"-\"; not starting with a digit)");
            else if (o.id == "render" || o.id == "camera" || o.id == "materials")
                rd.error(v, path + ".id",
                         "\"" + o.id + "\" is reserved (catalog overrides use it)");
            else if (ids.count(o.id))
                rd.error(v, path + ".id",
                         "duplicate object id \"" + o.id + "\" (first used on line " +
                             std::to_string(ids[o.id]) + ")");
            else
                ids[o.id] = v.Mark().line + 1;
        }
        v.reset(Reader::get(n, "material"));
        if (!v.IsDefined()) {
            rd.error(n, path + ".material", "missing required key \"material\"");
        } else if (rd.readString(v, path + ".material", o.material)) {
            int mi = s.findMaterial(o.material);
            if (mi < 0)
                rd.error(v, path + ".material",
                         "unknown material \"" + o.material + "\"" +
                             (materialNames.empty() ? " (no materials are defined)"
                                                    : didYouMean(o.material, materialNames)));
            else
                o.materialIndex = uint32_t(mi);
        }
        YAML::Node tr = Reader::get(n, "transform");
        if (tr.IsDefined())
            parseTransform(tr, path + ".transform", rd, o.transform, o.transformText);

        MeshData mesh;
        bool haveMesh = false;
        switch (o.type) {
        case ObjectType::Gem: {
            size_t beforeGem = rd.errorCount();
            parseGem(n, path, rd, o);
            if (rd.errorCount() != beforeGem) break; // checkGem needs every value read
            if (!o.gem.design.empty()) {
                haveMesh = loadDesign(Reader::get(n, "design"), path + ".design", baseDir, options,
                                      rd, o.gem, mesh);
                break;
            }
            std::vector<std::string> problems = checkGem(o.gem);
            for (auto& p : problems) reportGemProblem(n, path, p, rd);
            if (!problems.empty() || !options.buildMeshes) break;
            try {
                mesh = generateGem(o.gem);
                haveMesh = true;
            } catch (const std::exception& e) {
                rd.error(n, path, std::string("cannot cut this stone: ") + e.what());
            }
            break;
        }
        case ObjectType::Mesh: {
            v.reset(Reader::get(n, "file"));
            if (!v.IsDefined()) {
                rd.error(n, path + ".file", "missing required key \"file\"");
                break;
            }
            if (!rd.readString(v, path + ".file", o.file)) break;
            std::string why;
            auto resolved = resolveScenePath(o.file, baseDir, options.allowedPaths, why);
            if (!resolved) {
                rd.error(v, path + ".file", why);
                break;
            }
            o.resolvedFile = *resolved;
            if (!options.buildMeshes) {
                std::error_code ec;
                if (!std::filesystem::is_regular_file(o.resolvedFile, ec))
                    rd.error(v, path + ".file", "mesh file not found: " + o.file);
                break;
            }
            MeshLoadResult lr = loadMeshFile(o.resolvedFile);
            for (auto& e : lr.errors)
                rd.error(v, path + ".file",
                         e.rfind("mesh file not found", 0) == 0 ? "mesh file not found: " + o.file
                                                                : o.file + ": " + e);
            for (auto& w : lr.warnings) rd.warning(v, path + ".file", o.file + ": " + w);
            if (lr.ok()) {
                mesh = std::move(lr.mesh);
                haveMesh = true;
            }
            break;
        }
        case ObjectType::Quad: {
            v.reset(Reader::get(n, "vertices"));
            if (!v.IsDefined()) {
                rd.error(n, path + ".vertices", "missing required key \"vertices\" (4 points)");
                break;
            }
            if (!v.IsSequence() || v.size() != 4) {
                rd.error(v, path + ".vertices",
                         "expected a list of 4 points, got " +
                             (v.IsSequence() ? "a list of " + std::to_string(v.size())
                                             : describeNode(v)));
                break;
            }
            bool ok = true;
            for (int k = 0; k < 4; ++k)
                ok = rd.readVec3(v[k], path + ".vertices[" + std::to_string(k) + "]", o.quad[k]) &&
                     ok;
            if (!ok) break;
            Vec3d a(o.quad[0]), b(o.quad[1]), c(o.quad[2]), d(o.quad[3]);
            Vec3d nrm = cross(b - a, c - a) + cross(c - a, d - a);
            double size = std::max({length(b - a), length(c - b), length(d - c), length(a - d)});
            if (length(nrm) <= 1e-12 * size * size) {
                rd.error(v, path + ".vertices", "the quad has no area");
                break;
            }
            if (std::abs(dot(normalize(nrm), d - a)) > 1e-4 * size)
                rd.warning(v, path + ".vertices", "the 4 vertices are not in one plane");
            if (options.buildMeshes) {
                mesh = makeQuad(o.quad);
                haveMesh = true;
            }
            break;
        }
        case ObjectType::Sphere: {
            if (rebind(v, Reader::get(n, "center")).IsDefined())
                rd.readVec3(v, path + ".center", o.center);
            if (rebind(v, Reader::get(n, "radius")).IsDefined())
                rd.readFloat(v, path + ".radius", o.radius, Range::above(0));
            if (rebind(v, Reader::get(n, "subdivisions")).IsDefined())
                rd.readU32(v, path + ".subdivisions", o.subdivisions, 0, 8);
            if (rd.errorCount() == before && options.buildMeshes) {
                mesh = makeSphere(o.center, o.radius, o.subdivisions);
                haveMesh = true;
            }
            break;
        }
        case ObjectType::Box: {
            if (rebind(v, Reader::get(n, "min")).IsDefined())
                rd.readVec3(v, path + ".min", o.boxMin);
            if (rebind(v, Reader::get(n, "max")).IsDefined())
                rd.readVec3(v, path + ".max", o.boxMax);
            if (!(o.boxMin.x < o.boxMax.x && o.boxMin.y < o.boxMax.y && o.boxMin.z < o.boxMax.z)) {
                rd.error(Reader::get(n, "max").IsDefined() ? Reader::get(n, "max") : n,
                         path + ".max", "max must be greater than min in x, y and z");
                break;
            }
            if (rd.errorCount() == before && options.buildMeshes) {
                mesh = makeBox(o.boxMin, o.boxMax);
                haveMesh = true;
            }
            break;
        }
        }
        if (haveMesh && rd.errorCount() == before) {
            transformMesh(mesh, o.transform);
            o.mesh = std::make_shared<const MeshData>(std::move(mesh));
        }
        s.objects.push_back(std::move(o));
    }
}

// `ior: design`: the index (and dispersion) of the GemCad design cut from this material. With a
// dispersion D = n(430.8 nm) - n(686.7 nm) (the B-G interval gem tables give) it becomes the
// Cauchy law n = A + B/λ² through n(589.3 nm) = I with that spread.
void resolveDesignIors(const YAML::Node& root, Reader& rd, SceneDesc& s) {
    for (size_t mi = 0; mi < s.materials.size(); ++mi) {
        MaterialDesc& m = s.materials[mi];
        if (m.ior.preset != kDesignIor) continue;
        const GemDesc* from = nullptr;
        const GemDesc* other = nullptr; // a second design of another index or dispersion
        for (const ObjectDesc& o : s.objects) {
            if (o.type != ObjectType::Gem || o.materialIndex != mi || o.gem.design.empty() ||
                !o.gem.designIor)
                continue;
            if (!from)
                from = &o.gem;
            else if (from->designIor != o.gem.designIor ||
                     from->designDispersion != o.gem.designDispersion)
                other = &o.gem;
        }
        const YAML::Node at =
            Reader::get(Reader::get(Reader::get(root, "materials"), m.name), "ior");
        const std::string path = "materials." + m.name + ".ior";
        if (other) {
            rd.error(
                at, path,
                "ior: design, but the designs made of this material disagree: " + from->design +
                    " gives " + fmtNum(*from->designIor) + ", " + other->design + " gives " +
                    fmtNum(*other->designIor) + " (give each its own material)");
            continue;
        }
        if (!from) {
            rd.error(at, path,
                     "ior: design, but no gem with a GemCad design that gives an index (its \"I\" "
                     "line) is made of this material");
            continue;
        }
        if (from->designDispersion && *from->designDispersion > 0) {
            const double b =
                *from->designDispersion / (1 / (0.4308 * 0.4308) - 1 / (0.6867 * 0.6867));
            m.ior.kind = IorDesc::Kind::Cauchy;
            m.ior.cauchy = {*from->designIor - b / (0.5893 * 0.5893), b};
        } else {
            m.ior.kind = IorDesc::Kind::Constant;
            m.ior.constant = *from->designIor;
        }
    }
}

} // namespace gpm::detail
