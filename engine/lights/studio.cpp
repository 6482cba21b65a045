// Studio presets as environment maps: each is a radiance function of direction, averaged over
// 4 × 4 sub-texel directions so disc edges are antialiased rather than stair-stepped.
#include "engine/lights/studio.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>
#include <deque>
#include <mutex>

namespace gpm {

namespace {

constexpr float kDegree = kPi / 180.0f;
// Lightbox: the opening the viewer looks through. Dome: the viewer's head.
constexpr float kLightboxOpeningDeg = 15.0f, kDomeHeadDeg = 20.0f;
// Spots: small discs on black, each of radiance kSpotRadiance (× the light's scale).
constexpr float kSpotRadiusDeg = 2.5f, kSpotRadiance = 60.0f;
struct SpotPlace {
    float azimuthDeg, elevationDeg; // azimuth from the viewer's side of the stone
};
constexpr std::array<SpotPlace, 6> kSpots{
    {{30, 65}, {95, 45}, {150, 70}, {210, 40}, {265, 55}, {325, 35}}};

// Horizontal frame around the viewer: `toward` points at the viewer's azimuth.
struct ViewFrame {
    Vec3f toward, side, up{0, 1, 0};
    explicit ViewFrame(const Vec3f& view) {
        Vec3f h(view.x, 0, view.z);
        toward = lengthSquared(h) > 1e-8f ? normalize(h) : Vec3f(0, 0, 1);
        side = cross(up, toward);
    }
    Vec3f at(float azimuthDeg, float elevationDeg) const {
        float a = azimuthDeg * kDegree, e = elevationDeg * kDegree;
        return (toward * std::cos(a) + side * std::sin(a)) * std::cos(e) + up * std::sin(e);
    }
};

// A template, not std::function: 8M sub-texel calls at every studio render's start.
// `radiance` maps a direction to linear RGB. The sub-texel directions come from tables of
// sin/cos per sub-column and sub-row (the same floats uvToDirection computes, 6k trigonometric
// calls instead of 25M).
template <typename Radiance> EnvironmentMap rasterise(const Radiance& radiance) {
    constexpr int kSub = 4;
    std::vector<float> sinPhi(kStudioWidth * kSub), cosPhi(kStudioWidth * kSub);
    std::vector<float> sinTheta(kStudioHeight * kSub), cosTheta(kStudioHeight * kSub);
    for (int x = 0; x < kStudioWidth * kSub; ++x) {
        const float u = (float(x / kSub) + (float(x % kSub) + 0.5f) / kSub) / kStudioWidth;
        const float phi = 2.0f * kPi * u; // as uvToDirection: (2π)·u
        sinPhi[size_t(x)] = std::sin(phi), cosPhi[size_t(x)] = std::cos(phi);
    }
    for (int y = 0; y < kStudioHeight * kSub; ++y) {
        const float v = (float(y / kSub) + (float(y % kSub) + 0.5f) / kSub) / kStudioHeight;
        const float theta = kPi * v;
        sinTheta[size_t(y)] = std::sin(theta), cosTheta[size_t(y)] = std::cos(theta);
    }
    std::vector<Vec3f> texels(size_t(kStudioWidth) * kStudioHeight);
    tbb::parallel_for(0, kStudioHeight, [&](int y) {
        for (int x = 0; x < kStudioWidth; ++x) {
            Vec3f sum(0, 0, 0);
            for (int j = 0; j < kSub; ++j) {
                const size_t row = size_t(y * kSub + j);
                const float st = sinTheta[row], ct = cosTheta[row];
                for (int i = 0; i < kSub; ++i) {
                    const size_t col = size_t(x * kSub + i);
                    sum += radiance(Vec3f(st * sinPhi[col], ct, -st * cosPhi[col]));
                }
            }
            texels[size_t(y) * kStudioWidth + size_t(x)] = sum * (1.0f / float(kSub * kSub));
        }
    });
    return EnvironmentMap(kStudioWidth, kStudioHeight, std::move(texels));
}

Vec3f grey(float v) {
    return Vec3f(v, v, v);
}

} // namespace

float defaultHeadDegrees(StudioPreset preset) {
    switch (preset) {
    case StudioPreset::Lightbox:
    case StudioPreset::Aset:
        return kLightboxOpeningDeg;
    case StudioPreset::Dome:
        return kDomeHeadDeg;
    case StudioPreset::Spots:
    case StudioPreset::None:
        break;
    }
    return 0;
}

EnvironmentMap makeStudio(StudioPreset preset, const Vec3f& viewDir, const StudioShape& shape) {
    const Vec3f view = lengthSquared(viewDir) > 0 ? normalize(viewDir) : Vec3f(0, 1, 0);
    const float headDeg = shape.headDegrees.value_or(defaultHeadDegrees(preset));
    // A head of 0° hides nothing (cos 0 = 1 is never exceeded).
    const float cosHead = headDeg > 0 ? std::cos(headDeg * kDegree) : 2.0f;
    const bool hasTray = lengthSquared(shape.tray) > 0;
    const Vec3f tray = hasTray ? normalize(shape.tray) : Vec3f(0, 1, 0);
    auto lit = [=](const Vec3f& d) {
        return dot(d, view) <= cosHead && (!hasTray || dot(d, tray) > 0);
    };
    switch (preset) {
    case StudioPreset::Lightbox:
        return rasterise([=](const Vec3f& d) { return grey(lit(d) ? 1.0f : 0.0f); });
    case StudioPreset::Dome:
        return rasterise([=](const Vec3f& d) { return grey(d.y > 0 && lit(d) ? 1.0f : 0.0f); });
    case StudioPreset::Spots: {
        ViewFrame f(view);
        std::array<Vec3f, kSpots.size()> dirs;
        for (size_t i = 0; i < kSpots.size(); ++i)
            dirs[i] = f.at(kSpots[i].azimuthDeg, kSpots[i].elevationDeg);
        const float cosSpot = std::cos(kSpotRadiusDeg * kDegree);
        return rasterise([=](const Vec3f& d) {
            if (!lit(d)) return grey(0);
            for (const Vec3f& s : dirs)
                if (dot(d, s) > cosSpot) return grey(kSpotRadiance);
            return grey(0);
        });
    }
    case StudioPreset::Aset: {
        // Elevation above the tray (or the horizon): red from 45° up, green below, blue the
        // head, black below the plane: ASET's colours, one channel per source of light.
        const float sin45 = std::sqrt(0.5f);
        return rasterise([=](const Vec3f& d) {
            const float e = dot(d, tray);
            if (e <= 0) return grey(0);
            if (dot(d, view) > cosHead) return Vec3f(0, 0, 1);
            return e >= sin45 ? Vec3f(1, 0, 0) : Vec3f(0, 1, 0);
        });
    }
    case StudioPreset::None:
        break;
    }
    throw std::invalid_argument("makeStudio: no preset");
}

namespace {

// The last few studio maps made, by their exact inputs. A map is a pure function of them and
// costs ~0.1 s; a grade asks for each view's map twice (its white-diffuser level, then the
// render), and catalogs, optimisations and the job queue render the same studio over and over.
struct StudioKey {
    StudioPreset preset;
    Vec3f view;
    std::optional<float> head;
    Vec3f tray;
    bool operator==(const StudioKey&) const = default;
};
constexpr size_t kStudioCacheSize = 4; // ~10 MB a map

std::shared_ptr<const EnvironmentMap> cachedStudio(const StudioKey& key) {
    static std::mutex mutex;
    static std::deque<std::pair<StudioKey, std::shared_ptr<const EnvironmentMap>>> cache;
    {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& [k, map] : cache)
            if (k == key) return map;
    }
    // Made outside the lock (it runs in parallel); two threads asking at once both make it.
    auto map = std::make_shared<const EnvironmentMap>(
        makeStudio(key.preset, key.view, {key.head, key.tray}));
    std::lock_guard<std::mutex> lock(mutex);
    cache.emplace_front(key, map);
    if (cache.size() > kStudioCacheSize) cache.pop_back();
    return map;
}

} // namespace

std::shared_ptr<const EnvironmentMap> environmentMapFor(const LightDesc& light,
                                                        const Vec3f& viewDir) {
    if (light.type != LightType::Environment) return nullptr;
    if (light.studio != StudioPreset::None)
        return cachedStudio({light.studio, viewDir, light.headDegrees, light.tray});
    if (light.file.empty()) return nullptr;
    const std::string& path = light.resolvedFile.empty() ? light.file : light.resolvedFile;
    Mat4 rotation = light.rotateDegrees != 0
                        ? Mat4::rotate(Vec3d(light.rotateAxis), double(light.rotateDegrees))
                        : Mat4::identity();
    return std::make_shared<EnvironmentMap>(EnvironmentMap::load(path, rotation));
}

} // namespace gpm
