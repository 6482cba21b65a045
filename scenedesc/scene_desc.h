// The plain scene description: what a scene file says, fully defaulted and validated, with gem and
// primitive meshes already generated. The engine builds from this and never sees YAML.
#pragma once

#include "core/math.h"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gpm {

enum class IntegratorKind { Gpm, Pm, Pt };
enum class SpectralMode { Auto, On, Off };
enum class KernelKind { Silverman, Cone, Epanechnikov, Box };

const char* toString(IntegratorKind k);
// The kind toString names ("gpm", "pm", "pt"); false for any other name.
bool integratorFromString(const std::string& name, IntegratorKind& k);
const char* toString(SpectralMode m);
const char* toString(KernelKind k);

struct PhotonSettings {
    uint64_t caustic = 200000; // photons stored in the caustic map
    uint64_t global = 100000;  // photons stored in the global map; 0 disables it
    uint32_t nearest = 50;     // N nearest photons per estimate
    float maxRadius = 0.0f;    // 0 = no cap
    KernelKind kernel = KernelKind::Silverman;
    uint32_t finalGather = 0; // gather rays per query; 0 = read the global map directly
    // The samples of one pixel share a photon estimate made within this share of its radius, on
    // the same facet and side (and, for grouped maps, the same struck groups); 0 = every sample
    // makes its own (docs/photon-mapping.md, "pixel reuse").
    float pixelReuse = 0.1f;
    // Progressive passes shrink each estimate's squared radius by (i + alpha) / (i + 1) from
    // pass to pass (Knaus & Zwicker 2011); 1 keeps it (the passes then share one bias).
    float alpha = 2.0f / 3.0f;
    bool operator==(const PhotonSettings&) const = default;
};

struct GroupingSettings {
    uint32_t minPhotons = 3;
    float validFraction = 0.9f;
    float simplifyStep = 0.05f;
    float boundaryM = 1.25f;
    bool groupCaustic = true; // grouping.maps contains "caustic"
    bool groupGlobal = false; // grouping.maps contains "global"
    // Progressive passes carry each beam (merged history) and its boundary to the next pass
    // (docs/gpm.md, "Beams across passes"); false draws every pass's boundaries anew.
    bool carryBeams = true;
    bool operator==(const GroupingSettings&) const = default;
};

enum class Aov { Direct, Caustic, Indirect, Specular, Groups, Albedo, Normal };
const char* toString(Aov a);

// The pass count of a render bounded only by its time limit or target error (the most allowed).
constexpr uint32_t kOpenEndedPasses = 1000000;

struct RenderSettings {
    IntegratorKind integrator = IntegratorKind::Gpm;
    uint32_t width = 512, height = 512;
    uint32_t spp = 16;
    uint32_t maxDepth = 10;
    uint64_t seed = 1;
    uint32_t threads = 0; // 0 = all cores
    // Progressive rendering (docs/progressive.md): independent passes of `spp` samples each,
    // averaged; it stops after `passes`, before a pass predicted to end past `timeLimit` seconds
    // (0 = none), or once the estimated relative RMSE is below `targetError` (0 = none).
    uint32_t passes = 1; // kOpenEndedPasses when a time limit or target error is given alone
    float timeLimit = 0;
    float targetError = 0;
    // Passes summed together before they join the image's sums: one shard of a render split
    // over workers (docs/deploy.md). The grouping fixes the order of the floating-point sums, so
    // a render on one machine and one split over many give the same bits; 0 = automatic
    // (engine/render_shards.h, shardPlan).
    uint32_t shardPasses = 0;
    // Adaptive sampling (engine/progressive/adaptive_sampler.h): camera samples go where the
    // error is after a few uniform passes. Unset: on for time_limit and target_error renders.
    std::optional<bool> adaptive;
    // The one place the default is decided (the renderer and the memory estimate both ask).
    bool wantsAdaptive() const { return adaptive.value_or(timeLimit > 0 || targetError > 0); }
    SpectralMode spectral = SpectralMode::Auto;
    // A camera sample whose path disperses (only its hero wavelength survives a dispersive
    // refraction) is traced again for the other wavelengths of its set, `dispersionSplits` in all,
    // the results averaged: colour noise in a stone falls with no cost elsewhere. 1: hero only.
    uint32_t dispersionSplits = 4;
    PhotonSettings photons;
    GroupingSettings grouping;
    std::vector<Aov> aovs;
    bool operator==(const RenderSettings&) const = default;
};

struct CameraDesc {
    Vec3f from{0, 1, 3}, to{0, 0, 0}, up{0, 1, 0};
    float fov = 40.0f;          // vertical, degrees
    float aperture = 0.0f;      // lens radius; 0 = pinhole
    float focusDistance = 0.0f; // 0 = |to - from|
    bool operator==(const CameraDesc&) const = default;
};

// Index of refraction as a function of wavelength.
struct IorDesc {
    enum class Kind { Constant, Cauchy, Sellmeier };
    Kind kind = Kind::Constant;
    std::string preset;             // preset name if one was used ("" otherwise), for printing
    double constant = 1.5;          // Kind::Constant
    std::vector<double> cauchy;     // A, B[, C...]: n = A + B/λ² + C/λ⁴, λ in µm
    std::vector<double> sellmeierB; // n² = 1 + Σ Bᵢλ²/(λ² − Cᵢ), λ in µm, Cᵢ in µm²
    std::vector<double> sellmeierC;
    bool dispersive() const { return kind != Kind::Constant; }
    double eval(double lambdaNm) const; // defined in sceneformat/ior.cpp
    bool operator==(const IorDesc&) const = default;
};

enum class MaterialType { Matte, Mirror, Dielectric };
const char* toString(MaterialType t);

struct MaterialDesc {
    std::string name;
    MaterialType type = MaterialType::Matte;
    Vec3f color{0.5f, 0.5f, 0.5f}; // matte albedo / mirror reflectance / dielectric tint (1)
    IorDesc ior;                   // dielectric only
    Vec3f absorption{0, 0, 0};     // Beer-Lambert coefficient per scene unit, dielectric only
    bool operator==(const MaterialDesc&) const = default;
};

enum class LightType { Area, Point, Spot, Environment };
const char* toString(LightType t);

// Procedural studio environments (`type: studio`, docs/lights.md): an environment light whose
// radiance the engine generates around the camera's view of the scene.
enum class StudioPreset { None, Lightbox, Dome, Spots, Aset };
const char* toString(StudioPreset p);

struct LightDesc {
    LightType type = LightType::Point;
    Vec3f color{1, 1, 1};             // per-channel scale (or radiance for environment)
    std::optional<float> temperature; // black body in kelvin, replaces color when set
    float power = 1.0f;               // emitted flux in watts (not environment)
    Vec3f center{0, 0, 0};            // area
    Vec3f size{1, 1, 0};              // area: x = width, y = height (z unused)
    Vec3f normal{0, -1, 0};           // area: emitting side
    Vec3f position{0, 0, 0};          // point, spot
    Vec3f direction{0, -1, 0};        // spot
    float angle = 30.0f;              // spot half-angle, degrees
    // Environment only: radiance multiplier, and either a latitude-longitude image (path as
    // written and resolved, its size as read by the parser, the map's rotation into the world)
    // or a studio preset. Neither: the constant environment `color · scale`.
    float scale = 1.0f;
    std::string file, resolvedFile;
    int mapWidth = 0, mapHeight = 0;
    Vec3f rotateAxis{0, 1, 0};
    float rotateDegrees = 0;
    StudioPreset studio = StudioPreset::None;
    // Studios only: the viewer's head, a dark disc of this half-angle around the view (unset:
    // the preset's own), and a dark tray under the stone: no light from below the plane whose
    // up direction this is (zero: none; a set stone, or one lying on black velvet).
    std::optional<float> headDegrees;
    Vec3f tray{0, 0, 0};
    bool operator==(const LightDesc&) const = default;
};

// A triangle mesh in world space, ready for the engine.
struct MeshData {
    std::vector<Vec3f> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
    // Flat facet id per triangle: all triangles of one planar polygon share it (gem facets, quads).
    // Ids are local to the mesh, 0..facetCount-1.
    std::vector<uint32_t> facetIds;
    uint32_t facetCount = 0;
    // Optional per-facet kind label (gems: "table", "star", "bezel", ...), indexed by facet id.
    std::vector<std::string> facetKinds;
    size_t triangleCount() const { return triangles.size(); }
};

enum class ObjectType { Gem, Mesh, Quad, Sphere, Box };
const char* toString(ObjectType t);

// New cuts go at the end: the parser reads a cut name as its index in this order.
enum class GemCut { Brilliant, Emerald, Pear, Oval, Marquise, Cushion, Princess, Heart };
const char* toString(GemCut c);

// Gem proportions, as fractions of the girdle diameter (width for fancy cuts) and degrees.
struct GemProportions {
    float table = 0.56f;      // table width / diameter
    float crownAngle = 34.5f; // degrees
    float pavilionAngle = 40.75f;
    float girdle = 0.02f;   // girdle thickness / diameter
    float star = 0.55f;     // star facet length, share of the crown from table to girdle
    float lowerHalf = 0.8f; // lower half length, share of the pavilion depth
    float culet = 0.0f;     // culet width / diameter; 0 = pointed
    float corner = 0.15f;   // emerald: cut-corner leg / width (scene key `corner`)
    bool operator==(const GemProportions&) const = default;
};

struct GemDesc {
    GemCut cut = GemCut::Brilliant;
    float diameter = 1.0f; // girdle width
    float ratio = 1.0f;    // length / width (the cuts other than the brilliant)
    GemProportions proportions;
    uint32_t girdleFacets = 0; // 0 = the cut's default (16 flat segments; emerald 8, princess 4)
    // A GemCad design (sceneformat/gems/gemcad.h) instead of a generated cut: its path as written
    // and resolved. `diameter` then scales it to that girdle width, or is 0: the file's units.
    std::string design, resolvedDesign;
    // The design's `I` line: its refractive index and, if given, its dispersion (nG - nB), for a
    // material with `ior: design`.
    std::optional<double> designIor, designDispersion;
    bool operator==(const GemDesc&) const = default;
};

struct ObjectDesc {
    std::string id; // optional, for catalogs
    ObjectType type = ObjectType::Quad;
    std::string material;                   // name in SceneDesc::materials
    uint32_t materialIndex = 0;             // index into SceneDesc::materials
    std::vector<std::string> transformText; // transform as written, for printing back
    Mat4 transform;                         // already applied to `mesh`
    // Source parameters, kept for printing back and for stats.
    GemDesc gem;      // Gem
    std::string file; // Mesh: path as written; resolvedFile: absolute
    std::string resolvedFile;
    std::array<Vec3f, 4> quad{}; // Quad
    Vec3f center{0, 0, 0};       // Sphere
    float radius = 1.0f;
    uint32_t subdivisions = 5;
    Vec3f boxMin{0, 0, 0}, boxMax{1, 1, 1}; // Box
    // World-space triangles (shared so catalog items can reuse generated meshes).
    std::shared_ptr<const MeshData> mesh;
};

struct SceneDesc {
    std::string name = "scene";
    std::string sourceFile; // path of the scene file ("" for in-memory)
    RenderSettings render;
    CameraDesc camera;
    std::vector<MaterialDesc> materials;
    std::vector<LightDesc> lights;
    std::vector<ObjectDesc> objects;
    // Keys present in the file that the chosen integrator does not use ("photons.caustic", ...).
    std::vector<std::string> ignoredForIntegrator;

    int findMaterial(const std::string& n) const {
        for (size_t i = 0; i < materials.size(); ++i)
            if (materials[i].name == n) return int(i);
        return -1;
    }
    bool hasDispersiveMaterial() const {
        for (auto& m : materials)
            if (m.type == MaterialType::Dielectric && m.ior.dispersive()) return true;
        return false;
    }
};

} // namespace gpm
