// Sample warps: concentric disk (Shirley-Chiu), cosine hemisphere (Malley), sphere, cone.
#include "core/sampling.h"

#include <algorithm>
#include <cmath>

namespace gpm {

Vec2f sampleConcentricDisk(const Vec2f& u) {
    float ox = 2.0f * u.x - 1.0f, oy = 2.0f * u.y - 1.0f;
    if (ox == 0 && oy == 0) return {0, 0};
    float r, theta;
    if (std::abs(ox) > std::abs(oy)) {
        r = ox;
        theta = (kPi / 4) * (oy / ox);
    } else {
        r = oy;
        theta = kPi / 2 - (kPi / 4) * (ox / oy);
    }
    return {r * std::cos(theta), r * std::sin(theta)};
}

Vec3f sampleCosineHemisphere(const Vec2f& u) {
    Vec2f d = sampleConcentricDisk(u);
    float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
    return {d.x, d.y, z};
}

Vec3f sampleUniformSphere(const Vec2f& u) {
    float z = 1.0f - 2.0f * u.x;
    float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

Vec3f sampleUniformCone(const Vec2f& u, float cosMax) {
    float z = 1.0f - u.x * (1.0f - cosMax);
    float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

} // namespace gpm
