// Scene files to SceneDesc: top level, render, camera and materials (lights are in
// parser_lights.cpp, objects in parser_objects.cpp), with every key checked and every error
// located.
#include "core/files.h"
#include "sceneformat/ior_presets.h"
#include "sceneformat/scene_parse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace gpm {
namespace detail {

bool loadYaml(const std::string& text, Reader& rd, YAML::Node& out) {
    try {
        out.reset(YAML::Load(text));
        return true;
    } catch (const YAML::Exception& e) {
        int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
        int col = e.mark.column >= 0 ? e.mark.column + 1 : 0;
        rd.errorAt(line, col, "", "YAML syntax error: " + e.msg);
        return false;
    }
}

void sortErrors(std::vector<SceneError>& errors) {
    std::stable_sort(errors.begin(), errors.end(), [](const SceneError& a, const SceneError& b) {
        if (a.file != b.file) return false;
        return std::make_pair(a.line, a.column) < std::make_pair(b.line, b.column);
    });
}

// Reports keys valid for another `type` as "does not apply", others as unknown.
void checkTypedKeys(const YAML::Node& n, const std::string& path, Reader& rd,
                    const std::vector<std::string>& allowed, const std::vector<std::string>& all,
                    const std::string& what) {
    std::vector<SceneError> tmp;
    Reader probe(rd.file(), tmp);
    if (!probe.checkMap(n, path, all)) return;
    rd.noteNulls(n);
    for (auto& e : tmp) rd.errorAt(e.line, e.column, e.path, e.message);
    for (auto it = n.begin(); it != n.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        const std::string& k = it->first.Scalar();
        if (std::find(all.begin(), all.end(), k) != all.end() &&
            std::find(allowed.begin(), allowed.end(), k) == allowed.end())
            rd.error(it->first, path + "." + k, "\"" + k + "\" does not apply to " + what);
    }
}

namespace {

const std::vector<std::string> kTopKeys = {"version",   "name",   "render", "camera",
                                           "materials", "lights", "objects"};
const std::vector<std::string> kRenderKeys = {
    "integrator",       "width",        "height",   "spp",
    "max_depth",        "seed",         "threads",  "spectral",
    "photons",          "grouping",     "aovs",     "passes",
    "time_limit",       "target_error", "adaptive", "shard_passes",
    "dispersion_splits"};
const std::vector<std::string> kPhotonKeys = {
    "caustic", "global", "nearest", "max_radius", "kernel", "final_gather", "pixel_reuse", "alpha"};
const std::vector<std::string> kGroupingKeys = {"min_photons", "valid_fraction", "simplify_step",
                                                "boundary_m",  "maps",           "carry_beams"};
const std::vector<std::string> kIntegrators = {"gpm", "pm", "pt"};
const std::vector<std::string> kSpectral = {"auto", "on", "off"};
const std::vector<std::string> kKernels = {"silverman", "cone", "epanechnikov", "box"};
const std::vector<std::string> kAovs = {"direct", "caustic", "indirect", "specular",
                                        "groups", "albedo",  "normal"};
const std::vector<std::string> kMaps = {"caustic", "global"};

constexpr uint64_t kMaxPhotons = 1000000000ull;

void parsePhotons(const YAML::Node& n, Reader& rd, PhotonSettings& p) {
    const std::string base = "render.photons";
    if (!rd.checkMap(n, base, kPhotonKeys)) return;
    YAML::Node v;
    if (rebind(v, Reader::get(n, "caustic")).IsDefined())
        rd.readUInt(v, base + ".caustic", p.caustic, 0, kMaxPhotons);
    if (rebind(v, Reader::get(n, "global")).IsDefined())
        rd.readUInt(v, base + ".global", p.global, 0, kMaxPhotons);
    if (rebind(v, Reader::get(n, "nearest")).IsDefined())
        rd.readU32(v, base + ".nearest", p.nearest, 1, 10000);
    if (rebind(v, Reader::get(n, "max_radius")).IsDefined())
        rd.readFloat(v, base + ".max_radius", p.maxRadius, Range::atLeast(0));
    if (rebind(v, Reader::get(n, "kernel")).IsDefined()) {
        int k = rd.readEnum(v, base + ".kernel", kKernels);
        if (k >= 0) p.kernel = KernelKind(k);
    }
    if (rebind(v, Reader::get(n, "final_gather")).IsDefined())
        rd.readU32(v, base + ".final_gather", p.finalGather, 0, 65536);
    if (rebind(v, Reader::get(n, "pixel_reuse")).IsDefined())
        rd.readFloat(v, base + ".pixel_reuse", p.pixelReuse, Range::closed(0, 1));
    if (rebind(v, Reader::get(n, "alpha")).IsDefined())
        rd.readFloat(v, base + ".alpha", p.alpha, {0, 1, true, false});
}

void parseGrouping(const YAML::Node& n, Reader& rd, GroupingSettings& g) {
    const std::string base = "render.grouping";
    if (!rd.checkMap(n, base, kGroupingKeys)) return;
    YAML::Node v;
    if (rebind(v, Reader::get(n, "min_photons")).IsDefined())
        rd.readU32(v, base + ".min_photons", g.minPhotons, 1, 1000000);
    if (rebind(v, Reader::get(n, "valid_fraction")).IsDefined())
        rd.readFloat(v, base + ".valid_fraction", g.validFraction, {0, 1, true, false});
    if (rebind(v, Reader::get(n, "simplify_step")).IsDefined())
        rd.readFloat(v, base + ".simplify_step", g.simplifyStep, {0, 1, true, true});
    if (rebind(v, Reader::get(n, "boundary_m")).IsDefined())
        rd.readFloat(v, base + ".boundary_m", g.boundaryM, Range::closed(1.0, 1.5));
    if (rebind(v, Reader::get(n, "carry_beams")).IsDefined())
        rd.readBool(v, base + ".carry_beams", g.carryBeams);
    if (rebind(v, Reader::get(n, "maps")).IsDefined() && rd.checkSequence(v, base + ".maps")) {
        bool caustic = false, global = false, ok = true;
        for (size_t i = 0; i < v.size(); ++i) {
            std::string p = base + ".maps[" + std::to_string(i) + "]";
            int m = rd.readEnum(v[i], p, kMaps);
            if (m < 0) {
                ok = false;
                continue;
            }
            bool& flag = m == 0 ? caustic : global;
            if (flag) {
                rd.error(v[i], p, "\"" + kMaps[m] + "\" is listed twice");
                ok = false;
            }
            flag = true;
        }
        if (ok) {
            g.groupCaustic = caustic;
            g.groupGlobal = global;
        }
    }
}

void parseRender(const YAML::Node& n, Reader& rd, SceneDesc& s) {
    RenderSettings& r = s.render;
    if (!rd.checkMap(n, "render", kRenderKeys)) return;
    YAML::Node v;
    v.reset(Reader::get(n, "integrator"));
    int integrator = -1;
    if (!v.IsDefined())
        rd.error(n, "render.integrator",
                 "missing required key \"integrator\" (one of: " + joinList(kIntegrators) + ")");
    else if ((integrator = rd.readEnum(v, "render.integrator", kIntegrators)) >= 0)
        r.integrator = IntegratorKind(integrator);
    if (rebind(v, Reader::get(n, "width")).IsDefined())
        rd.readU32(v, "render.width", r.width, 1, 16384);
    if (rebind(v, Reader::get(n, "height")).IsDefined())
        rd.readU32(v, "render.height", r.height, 1, 16384);
    if (rebind(v, Reader::get(n, "spp")).IsDefined())
        rd.readU32(v, "render.spp", r.spp, 1, 1000000);
    if (rebind(v, Reader::get(n, "max_depth")).IsDefined())
        rd.readU32(v, "render.max_depth", r.maxDepth, 1, 1000);
    if (rebind(v, Reader::get(n, "seed")).IsDefined())
        rd.readUInt(v, "render.seed", r.seed, 0, UINT64_MAX);
    if (rebind(v, Reader::get(n, "threads")).IsDefined())
        rd.readU32(v, "render.threads", r.threads, 0, 1024);
    if (rebind(v, Reader::get(n, "passes")).IsDefined())
        rd.readU32(v, "render.passes", r.passes, 1, 1000000);
    if (rebind(v, Reader::get(n, "time_limit")).IsDefined())
        rd.readFloat(v, "render.time_limit", r.timeLimit, Range::closed(0, 7 * 24 * 3600));
    if (rebind(v, Reader::get(n, "target_error")).IsDefined())
        rd.readFloat(v, "render.target_error", r.targetError, Range::closed(0, 1));
    if (rebind(v, Reader::get(n, "shard_passes")).IsDefined())
        rd.readU32(v, "render.shard_passes", r.shardPasses, 0, 1000000);
    // A time limit or target error without a pass count means "until then", not one pass.
    if ((r.timeLimit > 0 || r.targetError > 0) && !Reader::get(n, "passes").IsDefined())
        r.passes = kOpenEndedPasses;
    if (rebind(v, Reader::get(n, "adaptive")).IsDefined()) {
        bool on = false;
        if (rd.readBool(v, "render.adaptive", on)) r.adaptive = on;
    }
    if (rebind(v, Reader::get(n, "spectral")).IsDefined()) {
        int m = rd.readEnum(v, "render.spectral", kSpectral);
        if (m >= 0) r.spectral = SpectralMode(m);
    }
    if (rebind(v, Reader::get(n, "dispersion_splits")).IsDefined())
        rd.readU32(v, "render.dispersion_splits", r.dispersionSplits, 1, 64);
    YAML::Node photons = Reader::get(n, "photons"), grouping = Reader::get(n, "grouping");
    if (photons.IsDefined()) parsePhotons(photons, rd, r.photons);
    if (grouping.IsDefined()) parseGrouping(grouping, rd, r.grouping);
    if (rebind(v, Reader::get(n, "aovs")).IsDefined() && rd.checkSequence(v, "render.aovs", true)) {
        std::vector<Aov> aovs;
        bool ok = true;
        for (size_t i = 0; i < v.size(); ++i) {
            std::string p = "render.aovs[" + std::to_string(i) + "]";
            int a = rd.readEnum(v[i], p, kAovs);
            if (a < 0) {
                ok = false;
                continue;
            }
            if (std::find(aovs.begin(), aovs.end(), Aov(a)) != aovs.end()) {
                rd.error(v[i], p, "\"" + kAovs[a] + "\" is listed twice");
                ok = false;
            }
            aovs.push_back(Aov(a));
        }
        if (ok) r.aovs = aovs;
    }
    // Keys the chosen integrator does not read: reported in stats, not an error.
    auto noteIgnored = [&](const YAML::Node& sec, const std::string& name) {
        if (!sec.IsDefined()) return;
        if (!sec.IsMap() || sec.size() == 0) {
            s.ignoredForIntegrator.push_back(name);
            return;
        }
        for (auto it = sec.begin(); it != sec.end(); ++it)
            if (it->first.IsScalar())
                s.ignoredForIntegrator.push_back(name + "." + it->first.Scalar());
    };
    if (integrator >= 0) {
        if (r.integrator == IntegratorKind::Pt) noteIgnored(photons, "photons");
        if (r.integrator != IntegratorKind::Gpm) noteIgnored(grouping, "grouping");
    }
    std::sort(s.ignoredForIntegrator.begin(), s.ignoredForIntegrator.end());
}

void parseCamera(const YAML::Node& n, Reader& rd, CameraDesc& c) {
    if (!rd.checkMap(n, "camera", {"from", "to", "up", "fov", "aperture", "focus_distance"}))
        return;
    YAML::Node v;
    if (rebind(v, Reader::get(n, "from")).IsDefined()) rd.readVec3(v, "camera.from", c.from);
    if (rebind(v, Reader::get(n, "to")).IsDefined()) rd.readVec3(v, "camera.to", c.to);
    if (rebind(v, Reader::get(n, "up")).IsDefined()) rd.readVec3(v, "camera.up", c.up);
    if (rebind(v, Reader::get(n, "fov")).IsDefined())
        rd.readFloat(v, "camera.fov", c.fov, {0, 180, true, true});
    if (rebind(v, Reader::get(n, "aperture")).IsDefined())
        rd.readFloat(v, "camera.aperture", c.aperture, Range::atLeast(0));
    if (rebind(v, Reader::get(n, "focus_distance")).IsDefined())
        rd.readFloat(v, "camera.focus_distance", c.focusDistance, Range::atLeast(0));
    Vec3f dir = c.to - c.from;
    if (length(dir) <= 0)
        rd.error(n, "camera", "\"from\" and \"to\" are the same point");
    else if (length(cross(normalize(dir), normalize(c.up))) < 1e-6f)
        rd.error(n, "camera.up", "\"up\" is zero or parallel to the viewing direction");
}

bool validName(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
        if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-')) return false;
    return true;
}

void parseMaterials(const YAML::Node& n, Reader& rd, SceneDesc& s) {
    if (!n.IsMap()) {
        rd.error(n, "materials", "expected a map of name: {type: ...}, got " + describeNode(n));
        return;
    }
    if (n.size() == 0) rd.error(n, "materials", "empty map (remove it or define a material)");
    rd.noteNulls(n);
    static const std::vector<std::string> all = {"type", "color", "ior", "absorption"};
    static const std::vector<std::string> types = {"matte", "mirror", "dielectric"};
    for (auto it = n.begin(); it != n.end(); ++it) {
        if (!it->first.IsScalar()) {
            rd.error(it->first, "materials", "material names must be text");
            continue;
        }
        MaterialDesc m;
        m.name = it->first.Scalar();
        std::string path = "materials." + m.name;
        if (!validName(m.name)) {
            rd.error(it->first, path,
                     "invalid material name (use letters, digits, \"_\" and \"-\")");
            continue;
        }
        if (s.findMaterial(m.name) >= 0) {
            rd.error(it->first, path, "duplicate material name \"" + m.name + "\"");
            continue;
        }
        const YAML::Node body = it->second; // by value: it->second lives in a temporary proxy
        if (!body.IsMap()) {
            rd.error(body, path, "expected a map {type: ..., ...}, got " + describeNode(body));
            s.materials.push_back(m);
            continue;
        }
        YAML::Node tn = Reader::get(body, "type");
        int t = -1;
        if (!tn.IsDefined())
            rd.error(body, path + ".type",
                     "missing required key \"type\" (matte, mirror or dielectric)");
        else
            t = rd.readEnum(tn, path + ".type", types);
        if (t < 0) {
            rd.checkMap(body, path, all);
            s.materials.push_back(m);
            continue;
        }
        m.type = MaterialType(t);
        std::vector<std::string> allowed =
            m.type == MaterialType::Dielectric ? all : std::vector<std::string>{"type", "color"};
        checkTypedKeys(body, path, rd, allowed, all, types[t] + " materials");
        if (m.type == MaterialType::Dielectric)
            m.color = Vec3f(1.0f);
        else if (m.type == MaterialType::Mirror)
            m.color = Vec3f(1.0f);
        YAML::Node v;
        // Albedo / reflectance / tint above 1 would create energy.
        if (rebind(v, Reader::get(body, "color")).IsDefined())
            rd.readColor(v, path + ".color", m.color, 1.0);
        if (m.type == MaterialType::Dielectric) {
            if (rebind(v, Reader::get(body, "ior")).IsDefined())
                parseIor(v, path + ".ior", rd, m.ior);
            if (rebind(v, Reader::get(body, "absorption")).IsDefined())
                rd.readColor(v, path + ".absorption", m.absorption);
        }
        s.materials.push_back(m);
    }
}

} // namespace

bool parseIor(const YAML::Node& n, const std::string& path, Reader& rd, IorDesc& out) {
    if (n.IsScalar()) {
        const std::string& s = n.Scalar();
        char* end = nullptr;
        std::strtod(s.c_str(), &end);
        bool numeric = n.Tag() != "!" && !s.empty() && end == s.c_str() + s.size();
        std::string l = s;
        for (char& c : l) c = char(std::tolower((unsigned char)c));
        if (numeric || l.find("nan") != std::string::npos || l.find("inf") != std::string::npos) {
            double v;
            if (!rd.readNumber(n, path, v, Range::closed(1.0, 10.0))) return false;
            out = IorDesc{};
            out.constant = v;
            return true;
        }
        if (l == "design") { // the gem's GemCad file gives it: resolveDesignIors
            out = IorDesc{};
            out.preset = kDesignIor;
            return true;
        }
        auto p = iorPreset(s);
        if (!p) {
            rd.error(n, path, "unknown IOR preset \"" + s + "\"" + didYouMean(s, iorPresetNames()));
            return false;
        }
        out = *p;
        return true;
    }
    if (!n.IsMap()) {
        rd.error(n, path,
                 "expected a number, a preset name, {cauchy: [A, B, ...]} or "
                 "{sellmeier: {b: [...], c: [...]}}, got " +
                     describeNode(n));
        return false;
    }
    if (!rd.checkMap(n, path, {"cauchy", "sellmeier"})) return false;
    YAML::Node ca = Reader::get(n, "cauchy"), se = Reader::get(n, "sellmeier");
    if (ca.IsDefined() == se.IsDefined()) {
        rd.error(n, path, "give exactly one of \"cauchy\" or \"sellmeier\"");
        return false;
    }
    auto readList = [&](const YAML::Node& l, const std::string& p, std::vector<double>& v,
                        Range r) {
        if (!rd.checkSequence(l, p)) return false;
        if (l.size() > 8) {
            rd.error(l, p, "at most 8 coefficients");
            return false;
        }
        bool ok = true;
        for (size_t i = 0; i < l.size(); ++i) {
            double c = 0;
            ok = rd.readNumber(l[i], p + "[" + std::to_string(i) + "]", c, r) && ok;
            v.push_back(c);
        }
        return ok;
    };
    IorDesc d;
    if (ca.IsDefined()) {
        d.kind = IorDesc::Kind::Cauchy;
        if (!readList(ca, path + ".cauchy", d.cauchy, Range::any())) return false;
    } else {
        d.kind = IorDesc::Kind::Sellmeier;
        if (!rd.checkMap(se, path + ".sellmeier", {"b", "c"})) return false;
        YAML::Node b = Reader::get(se, "b"), c = Reader::get(se, "c");
        if (!b.IsDefined() || !c.IsDefined()) {
            rd.error(se, path + ".sellmeier", "needs both \"b\" and \"c\" lists");
            return false;
        }
        bool ok = readList(b, path + ".sellmeier.b", d.sellmeierB, Range::any());
        ok = readList(c, path + ".sellmeier.c", d.sellmeierC, Range::atLeast(0)) && ok;
        if (!ok) return false;
        if (d.sellmeierB.size() != d.sellmeierC.size()) {
            rd.error(se, path + ".sellmeier", "\"b\" and \"c\" must have the same length");
            return false;
        }
    }
    // The formula must give a finite n >= 1 over the visible range (no Sellmeier pole inside).
    for (double lambda = 360; lambda <= 830; lambda += 2) {
        double l2 = lambda * lambda * 1e-6, n2 = 0;
        if (d.kind == IorDesc::Kind::Sellmeier) {
            n2 = 1;
            for (size_t i = 0; i < d.sellmeierB.size(); ++i) {
                double den = l2 - d.sellmeierC[i];
                if (std::abs(den) < 1e-6) {
                    n2 = -1;
                    break;
                }
                n2 += d.sellmeierB[i] * l2 / den;
            }
        } else {
            double nn = d.eval(lambda);
            n2 = nn * nn * (nn >= 0 ? 1 : -1);
        }
        if (!std::isfinite(n2) || n2 < 1.0 || n2 > 100.0) {
            char buf[128];
            std::snprintf(buf, sizeof buf,
                          "the formula does not give a refractive index between 1 and 10 at %g nm "
                          "(visible range 360-830 nm)",
                          lambda);
            rd.error(n, path, buf);
            return false;
        }
    }
    out = d;
    return true;
}

bool buildScene(const YAML::Node& root, Reader& rd, const std::string& baseDir,
                const ParseOptions& options, SceneDesc& s) {
    size_t before = rd.errorCount();
    rd.noteNulls(root);
    if (!root.IsDefined() || root.IsNull()) {
        rd.errorAt(1, 1, "",
                   "empty scene file (a scene needs at least \"version: 1\" and "
                   "\"render: {integrator: ...}\")");
        return false;
    }
    if (!rd.checkMap(root, "", kTopKeys)) return false;
    YAML::Node v = Reader::get(root, "version");
    if (Reader::get(root, "catalog").IsDefined())
        rd.error(Reader::keyNode(root, "catalog"), "catalog",
                 "this is a catalog file; it cannot be used as a scene");
    if (!v.IsDefined()) {
        rd.errorAt(1, 1, "version", "missing required key \"version\" (write \"version: 1\")");
    } else {
        uint64_t ver = 0;
        if (rd.readUInt(v, "version", ver, 0, 1000000) && ver != 1)
            rd.error(v, "version",
                     "unsupported version " + v.Scalar() + " (this gpm reads version 1)");
    }
    if (rebind(v, Reader::get(root, "name")).IsDefined()) {
        std::string name;
        if (rd.readString(v, "name", name)) {
            if (name.empty() || name.size() > 200)
                rd.error(v, "name", "the name must be 1 to 200 characters");
            else
                s.name = name;
        }
    }
    YAML::Node render = Reader::get(root, "render");
    if (!render.IsDefined())
        rd.errorAt(1, 1, "render",
                   "missing required key \"render\" (at least \"render: {integrator: gpm}\")");
    else
        parseRender(render, rd, s);
    if (rebind(v, Reader::get(root, "camera")).IsDefined()) parseCamera(v, rd, s.camera);
    if (rebind(v, Reader::get(root, "materials")).IsDefined()) parseMaterials(v, rd, s);
    if (rebind(v, Reader::get(root, "lights")).IsDefined() && rd.checkSequence(v, "lights"))
        for (size_t i = 0; i < v.size(); ++i)
            parseLight(v[i], "lights[" + std::to_string(i) + "]", baseDir, options, rd, s);
    if (rebind(v, Reader::get(root, "objects")).IsDefined() && rd.checkSequence(v, "objects"))
        parseObjects(v, rd, baseDir, options, s);
    resolveDesignIors(root, rd, s);
    if (s.lights.empty() && rd.errorCount() == before)
        rd.warning(root, "lights", "no lights: the image will be black");
    return rd.errorCount() == before;
}

} // namespace detail

using namespace detail;

SceneParseResult parseSceneText(const std::string& text, const std::string& virtualName,
                                const std::string& baseDir, const ParseOptions& options) {
    SceneParseResult res;
    Reader rd(virtualName, res.errors);
    YAML::Node root;
    if (loadYaml(text, rd, root)) {
        SceneDesc s;
        s.sourceFile = virtualName;
        if (buildScene(root, rd, baseDir, options, s)) res.scene = std::move(s);
    }
    sortErrors(res.errors);
    return res;
}

SceneParseResult parseSceneFile(const std::string& path, const ParseOptions& options) {
    std::string text;
    if (!readFile(path, text)) {
        SceneParseResult res;
        SceneError e;
        e.file = path;
        e.message = "cannot read the scene file";
        res.errors.push_back(e);
        return res;
    }
    std::filesystem::path p(path);
    std::string dir = p.parent_path().string();
    SceneParseResult res = parseSceneText(text, path, dir.empty() ? "." : dir, options);
    if (res.scene) {
        res.scene->sourceFile = path;
        // An unnamed scene is named after its file.
        YAML::Node root = YAML::Load(text);
        if (!Reader::get(root, "name").IsDefined()) res.scene->name = p.stem().string();
    }
    return res;
}

} // namespace gpm
