// printScene: a SceneDesc back to scene-language YAML with every default written out, so that
// parsing the output gives the same SceneDesc.
#include "scenedesc/printer.h"
#include "scenedesc/number_text.h"

#include <cctype>

#include <sstream>

namespace gpm {
namespace {

using detail::fmtNum;

std::string quote(const std::string& s) {
    bool plain = !s.empty();
    for (char c : s)
        if (!(std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.' || c == '/'))
            plain = false;
    // Words YAML would read as something else stay quoted.
    static const char* special[] = {"true", "false", "yes", "no", "on",
                                    "off",  "null",  "~",   "y",  "n"};
    std::string l = s;
    for (char& c : l) c = char(std::tolower((unsigned char)c));
    for (const char* w : special)
        if (l == w) plain = false;
    if (plain && (std::isdigit((unsigned char)s[0]) || s[0] == '-' || s[0] == '.')) plain = false;
    if (plain) return s;
    std::string q = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') q += '\\';
        if (c == '\n') {
            q += "\\n";
            continue;
        }
        q += c;
    }
    return q + "\"";
}

std::string vec(const Vec3f& v) {
    return "[" + fmtNum(v.x) + ", " + fmtNum(v.y) + ", " + fmtNum(v.z) + "]";
}
std::string list(const std::vector<double>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmtNum(v[i]);
    return s + "]";
}

std::string ior(const IorDesc& d) {
    if (!d.preset.empty()) return d.preset;
    switch (d.kind) {
    case IorDesc::Kind::Constant:
        return fmtNum(d.constant);
    case IorDesc::Kind::Cauchy:
        return "{cauchy: " + list(d.cauchy) + "}";
    case IorDesc::Kind::Sellmeier:
        return "{sellmeier: {b: " + list(d.sellmeierB) + ", c: " + list(d.sellmeierC) + "}}";
    }
    return "1.5";
}

} // namespace

std::string printScene(const SceneDesc& s) {
    std::ostringstream o;
    const RenderSettings& r = s.render;
    o << "version: 1\n";
    o << "name: " << quote(s.name) << "\n";
    o << "render:\n";
    o << "  integrator: " << toString(r.integrator) << "\n";
    o << "  width: " << r.width << "\n  height: " << r.height << "\n  spp: " << r.spp << "\n";
    o << "  max_depth: " << r.maxDepth << "\n  seed: " << r.seed << "\n  threads: " << r.threads
      << "\n";
    // Progressive keys only when set: a one-pass scene prints (and hashes) as it always did. One
    // pass with a time limit or target is written out: read back without it, the limit alone
    // would mean "passes until then".
    if (r.passes != 1 || r.timeLimit > 0 || r.targetError > 0)
        o << "  passes: " << r.passes << "\n";
    if (r.timeLimit != 0) o << "  time_limit: " << fmtNum(r.timeLimit) << "\n";
    if (r.targetError != 0) o << "  target_error: " << fmtNum(r.targetError) << "\n";
    if (r.shardPasses != 0) o << "  shard_passes: " << r.shardPasses << "\n";
    if (r.dispersionSplits != RenderSettings{}.dispersionSplits)
        o << "  dispersion_splits: " << r.dispersionSplits << "\n";
    if (r.adaptive) o << "  adaptive: " << (*r.adaptive ? "true" : "false") << "\n";
    o << "  spectral: " << toString(r.spectral) << "\n";
    // Sections the integrator ignores are printed only with the keys the source gave, so the
    // "ignored for this integrator" list survives a round trip.
    auto section = [&](const char* name, bool used,
                       const std::vector<std::pair<std::string, std::string>>& keys) {
        std::string prefix = std::string(name) + ".";
        std::vector<std::pair<std::string, std::string>> out;
        bool bare = false;
        for (auto& kv : keys) {
            bool given = false;
            for (auto& ig : s.ignoredForIntegrator) {
                if (ig == prefix + kv.first) given = true;
                if (ig == name) bare = true;
            }
            if (used || given) out.push_back(kv);
        }
        if (out.empty()) {
            if (bare) o << "  " << name << ": {}\n";
            return;
        }
        o << "  " << name << ":\n";
        for (auto& kv : out) o << "    " << kv.first << ": " << kv.second << "\n";
    };
    std::vector<std::pair<std::string, std::string>> pk = {
        {"caustic", std::to_string(r.photons.caustic)},
        {"global", std::to_string(r.photons.global)},
        {"nearest", std::to_string(r.photons.nearest)},
        {"max_radius", fmtNum(r.photons.maxRadius)},
        {"kernel", toString(r.photons.kernel)},
        {"final_gather", std::to_string(r.photons.finalGather)},
        {"pixel_reuse", fmtNum(r.photons.pixelReuse)}};
    // Only when set: a scene without it prints (and hashes) as before passes existed.
    if (r.photons.alpha != PhotonSettings{}.alpha) pk.push_back({"alpha", fmtNum(r.photons.alpha)});
    section("photons", r.integrator != IntegratorKind::Pt, pk);
    const GroupingSettings& g = r.grouping;
    // An empty maps list is not valid input: a scene grouping nothing prints no maps key.
    std::string maps = g.groupCaustic && g.groupGlobal ? "[caustic, global]"
                       : g.groupCaustic                ? "[caustic]"
                       : g.groupGlobal                 ? "[global]"
                                                       : "";
    std::vector<std::pair<std::string, std::string>> gk = {
        {"min_photons", std::to_string(g.minPhotons)},
        {"valid_fraction", fmtNum(g.validFraction)},
        {"simplify_step", fmtNum(g.simplifyStep)},
        {"boundary_m", fmtNum(g.boundaryM)}};
    if (!maps.empty()) gk.push_back({"maps", maps});
    if (!g.carryBeams) gk.push_back({"carry_beams", "false"}); // only when set, as alpha
    section("grouping", r.integrator == IntegratorKind::Gpm, gk);
    o << "  aovs: [";
    for (size_t i = 0; i < r.aovs.size(); ++i) o << (i ? ", " : "") << toString(r.aovs[i]);
    o << "]\n";
    const CameraDesc& c = s.camera;
    o << "camera:\n  from: " << vec(c.from) << "\n  to: " << vec(c.to) << "\n  up: " << vec(c.up)
      << "\n  fov: " << fmtNum(c.fov) << "\n  aperture: " << fmtNum(c.aperture)
      << "\n  focus_distance: " << fmtNum(c.focusDistance) << "\n";
    if (!s.materials.empty()) {
        o << "materials:\n";
        for (const MaterialDesc& m : s.materials) {
            o << "  " << quote(m.name) << ": {type: " << toString(m.type)
              << ", color: " << vec(m.color);
            if (m.type == MaterialType::Dielectric)
                o << ", ior: " << ior(m.ior) << ", absorption: " << vec(m.absorption);
            o << "}\n";
        }
    }
    if (!s.lights.empty()) {
        o << "lights:\n";
        for (const LightDesc& l : s.lights) {
            const bool studio = l.studio != StudioPreset::None;
            o << "  - {type: " << (studio ? "studio" : toString(l.type));
            if (l.temperature)
                o << ", temperature: " << fmtNum(*l.temperature);
            else
                o << ", color: " << vec(l.color);
            if (l.type != LightType::Environment) o << ", power: " << fmtNum(l.power);
            switch (l.type) {
            case LightType::Area:
                o << ", center: " << vec(l.center) << ", size: [" << fmtNum(l.size.x) << ", "
                  << fmtNum(l.size.y) << "], normal: " << vec(l.normal);
                break;
            case LightType::Point:
                o << ", position: " << vec(l.position);
                break;
            case LightType::Spot:
                o << ", position: " << vec(l.position) << ", direction: " << vec(l.direction)
                  << ", angle: " << fmtNum(l.angle);
                break;
            case LightType::Environment:
                // Only what is set, so scenes without maps keep their printed form and hash.
                if (studio) o << ", preset: " << toString(l.studio);
                if (l.headDegrees) o << ", head: " << fmtNum(*l.headDegrees);
                if (lengthSquared(l.tray) > 0) o << ", tray: " << vec(l.tray);
                if (l.scale != 1.0f) o << ", scale: " << fmtNum(l.scale);
                if (!l.file.empty()) o << ", file: " << quote(l.file);
                if (l.rotateDegrees != 0)
                    o << ", rotate: {axis: " << vec(l.rotateAxis)
                      << ", degrees: " << fmtNum(l.rotateDegrees) << "}";
                break;
            }
            o << "}\n";
        }
    }
    if (!s.objects.empty()) {
        o << "objects:\n";
        for (const ObjectDesc& ob : s.objects) {
            o << "  - type: " << toString(ob.type) << "\n";
            if (!ob.id.empty()) o << "    id: " << quote(ob.id) << "\n";
            o << "    material: " << quote(ob.material) << "\n";
            switch (ob.type) {
            case ObjectType::Gem: {
                const GemDesc& gd = ob.gem;
                const GemProportions& p = gd.proportions;
                if (!gd.design.empty()) {
                    o << "    design: " << quote(gd.design) << "\n";
                    if (gd.diameter > 0) o << "    diameter: " << fmtNum(gd.diameter) << "\n";
                    break;
                }
                o << "    cut: " << toString(gd.cut) << "\n    diameter: " << fmtNum(gd.diameter)
                  << "\n";
                if (gd.cut != GemCut::Brilliant) o << "    ratio: " << fmtNum(gd.ratio) << "\n";
                o << "    proportions: {table: " << fmtNum(p.table)
                  << ", crown_angle: " << fmtNum(p.crownAngle)
                  << ", pavilion_angle: " << fmtNum(p.pavilionAngle)
                  << ", girdle: " << fmtNum(p.girdle) << ", star: " << fmtNum(p.star)
                  << ", lower_half: " << fmtNum(p.lowerHalf) << ", culet: " << fmtNum(p.culet)
                  << ", corner: " << fmtNum(p.corner) << "}\n";
                o << "    girdle_facets: " << gd.girdleFacets << "\n";
                break;
            }
            case ObjectType::Mesh:
                o << "    file: " << quote(ob.file) << "\n";
                break;
            case ObjectType::Quad:
                o << "    vertices: [" << vec(ob.quad[0]) << ", " << vec(ob.quad[1]) << ", "
                  << vec(ob.quad[2]) << ", " << vec(ob.quad[3]) << "]\n";
                break;
            case ObjectType::Sphere:
                o << "    center: " << vec(ob.center) << "\n    radius: " << fmtNum(ob.radius)
                  << "\n    subdivisions: " << ob.subdivisions << "\n";
                break;
            case ObjectType::Box:
                o << "    min: " << vec(ob.boxMin) << "\n    max: " << vec(ob.boxMax) << "\n";
                break;
            }
            if (!ob.transformText.empty()) {
                o << "    transform:\n";
                for (const std::string& t : ob.transformText) o << "      - " << t << "\n";
            }
        }
    }
    return o.str();
}

} // namespace gpm
