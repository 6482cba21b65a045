// Studio presets as environment maps: each is a radiance function of direction, averaged over
// 4 × 4 sub-texel directions so disc edges are antialiased rather than stair-stepped.
#include "engine/lights/studio.h"

#include <tbb/parallel_for.h>

#include <array>
#include <cmath>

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
template <typename Radiance> EnvironmentMap rasterise(const Radiance& radiance) {
    constexpr int kSub = 4;
    std::vector<Vec3f> texels(size_t(kStudioWidth) * kStudioHeight);
    tbb::parallel_for(0, kStudioHeight, [&](int y) {
        for (int x = 0; x < kStudioWidth; ++x) {
            float sum = 0;
            for (int j = 0; j < kSub; ++j)
                for (int i = 0; i < kSub; ++i) {
                    Vec2f uv((float(x) + (float(i) + 0.5f) / kSub) / kStudioWidth,
                             (float(y) + (float(j) + 0.5f) / kSub) / kStudioHeight);
                    sum += radiance(EnvironmentMap::uvToDirection(uv));
                }
            float v = sum / float(kSub * kSub);
            texels[size_t(y) * kStudioWidth + size_t(x)] = Vec3f(v, v, v);
        }
    });
    return EnvironmentMap(kStudioWidth, kStudioHeight, std::move(texels));
}

} // namespace

EnvironmentMap makeStudio(StudioPreset preset, const Vec3f& viewDir) {
    const Vec3f view = lengthSquared(viewDir) > 0 ? normalize(viewDir) : Vec3f(0, 1, 0);
    switch (preset) {
    case StudioPreset::Lightbox: {
        const float cosOpening = std::cos(kLightboxOpeningDeg * kDegree);
        return rasterise([=](const Vec3f& d) { return dot(d, view) > cosOpening ? 0.0f : 1.0f; });
    }
    case StudioPreset::Dome: {
        const float cosHead = std::cos(kDomeHeadDeg * kDegree);
        return rasterise(
            [=](const Vec3f& d) { return d.y > 0 && dot(d, view) <= cosHead ? 1.0f : 0.0f; });
    }
    case StudioPreset::Spots: {
        ViewFrame f(view);
        std::array<Vec3f, kSpots.size()> dirs;
        for (size_t i = 0; i < kSpots.size(); ++i)
            dirs[i] = f.at(kSpots[i].azimuthDeg, kSpots[i].elevationDeg);
        const float cosSpot = std::cos(kSpotRadiusDeg * kDegree);
        return rasterise([=](const Vec3f& d) {
            for (const Vec3f& s : dirs)
                if (dot(d, s) > cosSpot) return kSpotRadiance;
            return 0.0f;
        });
    }
    case StudioPreset::None:
        break;
    }
    throw std::invalid_argument("makeStudio: no preset");
}

std::shared_ptr<const EnvironmentMap> environmentMapFor(const LightDesc& light,
                                                        const Vec3f& viewDir) {
    if (light.type != LightType::Environment) return nullptr;
    if (light.studio != StudioPreset::None)
        return std::make_shared<EnvironmentMap>(makeStudio(light.studio, viewDir));
    if (light.file.empty()) return nullptr;
    const std::string& path = light.resolvedFile.empty() ? light.file : light.resolvedFile;
    Mat4 rotation = light.rotateDegrees != 0
                        ? Mat4::rotate(Vec3d(light.rotateAxis), double(light.rotateDegrees))
                        : Mat4::identity();
    return std::make_shared<EnvironmentMap>(EnvironmentMap::load(path, rotation));
}

} // namespace gpm
