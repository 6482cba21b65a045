// Warping uniform samples in [0,1)^2 to the disk, hemisphere, sphere and cone (pbrt-v4's
// sampling functions, chapter A.5), shared by materials, lights and integrators.
#pragma once

#include "core/math.h"

#include <cmath>
#include <cstdint>

namespace gpm {

// Cosine-weighted hemisphere sample around +z (Malley's method on a concentric disk).
Vec3f sampleCosineHemisphere(const Vec2f& u);
Vec2f sampleConcentricDisk(const Vec2f& u);
Vec3f sampleUniformSphere(const Vec2f& u);
// Uniform direction in the cone around +z with cos θ >= cosMax.
Vec3f sampleUniformCone(const Vec2f& u, float cosMax);
// Uniform barycentrics (b1, b2) on a triangle (point = (1 - b1 - b2)·a + b1·b + b2·c).
inline Vec2f sampleUniformTriangle(const Vec2f& u) {
    float s = std::sqrt(u.x);
    return {s * (1 - u.y), s * u.y};
}

// Element i of the golden-ratio (R1) sequence rotated by `offset`: frac(offset + i·φ⁻¹). Any
// run of consecutive elements is evenly spread over [0,1) (the low-discrepancy stratification
// of the wavelengths a pixel's samples or a pass's photons draw), for any count.
inline float goldenSequence(float offset, uint64_t i) {
    double x = double(offset) + double(i % (1ull << 52)) * 0.61803398874989484820;
    float f = float(x - std::floor(x));
    return f < 1.0f ? f : 0.0f;
}

} // namespace gpm
