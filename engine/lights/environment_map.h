// An environment's radiance as a latitude-longitude image, importance sampled by luminance:
// the image-based light of `{type: environment, file: ...}` and of the studio presets.
#pragma once

#include "core/distribution.h"
#include "core/math.h"

#include <string>
#include <vector>

namespace gpm {

// Texel (u, v) of a width × height map looks along the map-frame direction
//   φ = 2π·u, θ = π·v:  (sin θ sin φ, cos θ, −sin θ cos φ)
// so row 0 is the zenith (+y), the image's centre column looks along +z and its left and right
// edges along −z (Mitsuba 3's convention for a y-up world). Radiance is constant over a texel,
// so the sampling pdf and the radiance the integrators see agree exactly.
class EnvironmentMap {
public:
    EnvironmentMap() = default;
    // texels: width × height linear RGB radiance, top row first. Negative and non-finite
    // values become 0 and are counted (repairedTexels). `rotation` turns map directions into
    // world directions.
    EnvironmentMap(int width, int height, std::vector<Vec3f> texels, const Mat4& rotation = {});

    // Reads an OpenEXR or Radiance HDR (any format core/image_file.h reads) as linear RGB; one
    // channel is grey. Throws std::runtime_error naming the file on failure.
    static EnvironmentMap load(const std::string& path, const Mat4& rotation = {});

    Vec3f radiance(const Vec3f& worldDir) const; // radiance arriving from worldDir
    // Radiance and sampling pdf of worldDir in one lookup (next-event estimation needs both).
    Vec3f lookup(const Vec3f& worldDir, float& pdf) const;
    // A world direction towards the environment, its solid-angle pdf and its radiance.
    // pdf 0: nothing to sample (an all-black map).
    Vec3f sample(const Vec2f& u, float& pdf, Vec3f& rgb) const;
    float pdf(const Vec3f& worldDir) const;
    // ∫ L dω over the sphere, per channel.
    const Vec3f& integral() const { return m_integral; }

    int width() const { return m_width; }
    int height() const { return m_height; }
    size_t repairedTexels() const { return m_repaired; }
    size_t bytes() const;
    // Memory for a map of this size (the estimate before loading): texels, and per texel a
    // float value and a double CDF entry in its row and the marginal. Inline: the memory
    // estimate uses it where the engine's sources are not linked (the HTTP fuzz target).
    static size_t bytesFor(int width, int height) {
        const size_t w = size_t(width > 0 ? width : 0), h = size_t(height > 0 ? height : 0);
        return w * h * sizeof(Vec3f) + (w + 1) * h * (sizeof(float) + sizeof(double)) +
               (h + 1) * (sizeof(float) + sizeof(double));
    }

    // Map-frame direction ↔ (u, v) in [0,1)²; exposed for tests.
    static Vec2f directionToUv(const Vec3f& d);
    static Vec3f uvToDirection(const Vec2f& uv);

private:
    size_t texelIndex(const Vec2f& uv) const;
    Vec3f toMap(const Vec3f& worldDir) const;
    Vec3f toWorld(const Vec3f& mapDir) const;

    int m_width = 0, m_height = 0;
    std::vector<Vec3f> m_texels;
    Distribution2D m_distribution;                // luminance · sin θ per texel
    float m_rot[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}; // map → world, row-major
    Vec3f m_integral{0, 0, 0};
    size_t m_repaired = 0;
};

} // namespace gpm
