// Pinhole and thin-lens cameras; vertical field of view in degrees. Film coordinates are pixels:
// (0,0) the top-left corner of the image, x right, y down.
#pragma once

#include "core/math.h"
#include "core/ray.h"
#include "scenedesc/scene_desc.h"

namespace gpm {

class Camera {
public:
    Camera() = default;
    Camera(const CameraDesc& desc, int width, int height);

    // Ray through film position (fx, fy) in pixels; uLens picks the point on the lens (ignored
    // by a pinhole). Direction is unit length, tmin 0, tmax ∞.
    Ray generateRay(float fx, float fy, const Vec2f& uLens) const;

    const Vec3f& position() const { return m_from; }
    const Vec3f& forward() const { return m_forward; }
    bool isPinhole() const { return m_lensRadius <= 0; }
    int width() const { return m_width; }
    int height() const { return m_height; }

private:
    Vec3f m_from, m_forward, m_right, m_up;
    float m_tanHalfFov = 0.36f, m_aspect = 1;
    float m_lensRadius = 0, m_focusDistance = 1;
    int m_width = 1, m_height = 1;
};

} // namespace gpm
