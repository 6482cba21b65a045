// Warping uniform samples in [0,1)^2 to the disk, hemisphere, sphere and cone (pbrt-v4's
// sampling functions, chapter A.5), shared by materials, lights and integrators.
#pragma once

#include "core/math.h"

namespace gpm {

// Cosine-weighted hemisphere sample around +z (Malley's method on a concentric disk).
Vec3f sampleCosineHemisphere(const Vec2f& u);
Vec2f sampleConcentricDisk(const Vec2f& u);
Vec3f sampleUniformSphere(const Vec2f& u);
// Uniform direction in the cone around +z with cos θ >= cosMax.
Vec3f sampleUniformCone(const Vec2f& u, float cosMax);

} // namespace gpm
