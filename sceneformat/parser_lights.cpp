// Scene lights: area, point, spot, the environment (constant, an HDR image, or a studio
// preset), with every key checked and every error located.
#include "core/image_file.h"
#include "sceneformat/paths.h"
#include "sceneformat/scene_parse.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace gpm::detail {
namespace {

// "studio" is an environment light with a generated map (LightDesc::studio), so it follows the
// LightType values in this list.
const std::vector<std::string> kLightTypes = {"area", "point", "spot", "environment", "studio"};
const std::vector<std::string> kLightKeys = {
    "type",        "center", "size", "normal", "position", "direction", "angle", "color",
    "temperature", "power",  "file", "rotate", "scale",    "preset",    "head",  "tray"};
const std::vector<std::string> kStudioPresets = {"lightbox", "dome", "spots", "aset"};
constexpr int kStudioType = 4;

// The largest map accepted: 16k × 8k texels (1.5 GB of RGB floats and their distribution).
constexpr long long kMaxMapTexels = 16384LL * 8192LL;

// An image environment's file: the path rules, a format we read as radiance, and a header
// that opens (core/image_file.h), whose size the memory estimate needs before anything is loaded.
void readMapFile(const YAML::Node& at, const std::string& path, const std::string& baseDir,
                 const ParseOptions& options, Reader& rd, LightDesc& l) {
    std::string ext = std::filesystem::path(l.file).extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    if (ext != ".exr" && ext != ".hdr") {
        rd.error(at, path,
                 "an environment map is an OpenEXR (.exr) or Radiance (.hdr) image of "
                 "linear radiance, not \"" +
                     ext + "\"");
        return;
    }
    std::string why;
    auto resolved = resolveScenePath(l.file, baseDir, options.allowedPaths, why);
    if (!resolved) {
        rd.error(at, path, why);
        return;
    }
    l.resolvedFile = *resolved;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(l.resolvedFile, ec)) {
        rd.error(at, path, "environment map not found: " + l.file);
        return;
    }
    ImageFileInfo info;
    std::string e;
    if (!readImageInfo(l.resolvedFile, info, e)) {
        rd.error(at, path, l.file + ": not a readable image" + (e.empty() ? "" : " (" + e + ")"));
        return;
    }
    l.mapWidth = info.width, l.mapHeight = info.height;
    if (l.mapWidth < 2 || l.mapHeight < 1 || info.channels < 1) {
        rd.error(at, path, l.file + ": the image has no pixels");
        return;
    }
    if (static_cast<long long>(l.mapWidth) * l.mapHeight > kMaxMapTexels) {
        rd.error(at, path,
                 l.file + ": " + std::to_string(l.mapWidth) + "x" + std::to_string(l.mapHeight) +
                     " is larger than the 16384x8192 texels an environment may have");
        return;
    }
    if (l.mapWidth != 2 * l.mapHeight)
        rd.warning(at, path,
                   l.file + " is " + std::to_string(l.mapWidth) + "x" +
                       std::to_string(l.mapHeight) +
                       ": a latitude-longitude map is twice as wide as high, so this "
                       "one is stretched");
}

void parseEnvironment(const YAML::Node& n, const std::string& path, bool studio,
                      const std::string& baseDir, const ParseOptions& options, Reader& rd,
                      LightDesc& l) {
    YAML::Node v;
    if (rebind(v, Reader::get(n, "scale")).IsDefined())
        rd.readFloat(v, path + ".scale", l.scale, Range::closed(0, 1e6));
    if (studio) {
        if (!rebind(v, Reader::get(n, "preset")).IsDefined()) {
            rd.error(n, path + ".preset",
                     "missing required key \"preset\" (" + joinList(kStudioPresets) + ")");
            return;
        }
        int p = rd.readEnum(v, path + ".preset", kStudioPresets);
        if (p >= 0) l.studio = StudioPreset(p + 1);
        if (rebind(v, Reader::get(n, "head")).IsDefined()) {
            float deg = 0;
            if (rd.readFloat(v, path + ".head", deg, Range::closed(0, 90))) l.headDegrees = deg;
        }
        if (rebind(v, Reader::get(n, "tray")).IsDefined() &&
            rd.readVec3(v, path + ".tray", l.tray) && length(l.tray) <= 0)
            rd.error(v, path + ".tray", "the tray's up direction must not be zero");
        return;
    }
    YAML::Node file = Reader::get(n, "file"), rot = Reader::get(n, "rotate");
    if (rot.IsDefined() && !file.IsDefined())
        rd.error(rot, path + ".rotate", "\"rotate\" turns an environment map: give \"file\" too");
    if (!file.IsDefined()) return;
    if (!rd.readString(file, path + ".file", l.file)) return;
    readMapFile(file, path + ".file", baseDir, options, rd, l);
    if (!rot.IsDefined() || !rd.checkMap(rot, path + ".rotate", {"axis", "degrees"})) return;
    YAML::Node ax = Reader::get(rot, "axis"), dg = Reader::get(rot, "degrees");
    if (!ax.IsDefined() || !dg.IsDefined()) {
        rd.error(rot, path + ".rotate", "rotate needs both \"axis\" and \"degrees\"");
        return;
    }
    if (rd.readVec3(ax, path + ".rotate.axis", l.rotateAxis) && length(l.rotateAxis) <= 0)
        rd.error(ax, path + ".rotate.axis", "the rotation axis must not be zero");
    rd.readFloat(dg, path + ".rotate.degrees", l.rotateDegrees, Range::closed(-360, 360));
}

} // namespace

void parseLight(const YAML::Node& n, const std::string& path, const std::string& baseDir,
                const ParseOptions& options, Reader& rd, SceneDesc& s) {
    LightDesc l;
    if (!n.IsMap()) {
        rd.error(n, path, "expected a map {type: ..., ...}, got " + describeNode(n));
        return;
    }
    YAML::Node tn = Reader::get(n, "type");
    int t = -1;
    if (!tn.IsDefined())
        rd.error(n, path + ".type",
                 "missing required key \"type\" (" + joinList(kLightTypes) + ")");
    else
        t = rd.readEnum(tn, path + ".type", kLightTypes);
    if (t < 0) {
        rd.checkMap(n, path, kLightKeys);
        return;
    }
    const bool studio = t == kStudioType;
    l.type = studio ? LightType::Environment : LightType(t);
    std::vector<std::string> allowed = {"type", "color", "temperature"};
    switch (l.type) {
    case LightType::Area:
        allowed.insert(allowed.end(), {"center", "size", "normal", "power"});
        break;
    case LightType::Point:
        allowed.insert(allowed.end(), {"position", "power"});
        break;
    case LightType::Spot:
        allowed.insert(allowed.end(), {"position", "direction", "angle", "power"});
        break;
    case LightType::Environment:
        if (studio)
            allowed = {"type", "color", "preset", "scale", "head", "tray"};
        else
            allowed.insert(allowed.end(), {"file", "rotate", "scale"});
        break;
    }
    checkTypedKeys(n, path, rd, allowed, kLightKeys, kLightTypes[t] + " lights");
    YAML::Node v;
    YAML::Node color = Reader::get(n, "color"), temp = Reader::get(n, "temperature");
    if (color.IsDefined() && temp.IsDefined())
        rd.error(temp, path + ".temperature", "give either \"color\" or \"temperature\", not both");
    if (color.IsDefined()) rd.readColor(color, path + ".color", l.color);
    if (temp.IsDefined()) {
        float k = 0;
        if (rd.readFloat(temp, path + ".temperature", k, Range::closed(1000, 40000)))
            l.temperature = k;
    }
    if (l.type != LightType::Environment && rebind(v, Reader::get(n, "power")).IsDefined())
        rd.readFloat(v, path + ".power", l.power, Range::above(0));
    if (l.type == LightType::Area) {
        if (rebind(v, Reader::get(n, "center")).IsDefined())
            rd.readVec3(v, path + ".center", l.center);
        if (rebind(v, Reader::get(n, "size")).IsDefined()) {
            Range pos = Range::above(0);
            if (v.IsScalar()) {
                float w = 0;
                if (rd.readFloat(v, path + ".size", w, pos)) l.size = Vec3f(w, w, 0);
            } else if (v.IsSequence() && v.size() == 2) {
                float w = 0, h = 0;
                bool ok = rd.readFloat(v[0], path + ".size[0]", w, pos);
                ok = rd.readFloat(v[1], path + ".size[1]", h, pos) && ok;
                if (ok) l.size = Vec3f(w, h, 0);
            } else {
                rd.error(v, path + ".size",
                         "expected [width, height] or one number, got " + describeNode(v));
            }
        }
        if (rebind(v, Reader::get(n, "normal")).IsDefined() &&
            rd.readVec3(v, path + ".normal", l.normal) && length(l.normal) <= 0)
            rd.error(v, path + ".normal", "the normal must not be zero");
    }
    if (l.type == LightType::Point || l.type == LightType::Spot)
        if (rebind(v, Reader::get(n, "position")).IsDefined())
            rd.readVec3(v, path + ".position", l.position);
    if (l.type == LightType::Spot) {
        if (rebind(v, Reader::get(n, "direction")).IsDefined() &&
            rd.readVec3(v, path + ".direction", l.direction) && length(l.direction) <= 0)
            rd.error(v, path + ".direction", "the direction must not be zero");
        if (rebind(v, Reader::get(n, "angle")).IsDefined())
            rd.readFloat(v, path + ".angle", l.angle, {0, 90, true, false});
    }
    if (l.type == LightType::Environment)
        parseEnvironment(n, path, studio, baseDir, options, rd, l);
    s.lights.push_back(l);
}

} // namespace gpm::detail
