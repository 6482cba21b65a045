// Pinhole and thin-lens camera ray generation.
#include "engine/camera/camera.h"

#include "core/sampling.h"

#include <cmath>

namespace gpm {

Camera::Camera(const CameraDesc& desc, int width, int height)
    : m_from(desc.from), m_width(std::max(1, width)), m_height(std::max(1, height)) {
    Vec3f toTarget = desc.to - desc.from;
    float dist = length(toTarget);
    m_forward = dist > 0 ? toTarget / dist : Vec3f(0, 0, -1);
    Vec3f up = normalize(desc.up);
    m_right = normalize(cross(m_forward, up));
    if (lengthSquared(m_right) == 0) m_right = Frame(m_forward).s; // up parallel to the view
    m_up = cross(m_right, m_forward);
    m_tanHalfFov = std::tan(0.5f * desc.fov * kPi / 180.0f);
    m_aspect = float(m_width) / float(m_height);
    m_lensRadius = std::max(0.0f, desc.aperture);
    m_focusDistance = desc.focusDistance > 0 ? desc.focusDistance : (dist > 0 ? dist : 1.0f);
}

Ray Camera::generateRay(float fx, float fy, const Vec2f& uLens) const {
    float sx = (2.0f * fx / float(m_width) - 1.0f) * m_tanHalfFov * m_aspect;
    float sy = (1.0f - 2.0f * fy / float(m_height)) * m_tanHalfFov;
    Vec3f d = m_forward + m_right * sx + m_up * sy; // point on the plane at distance 1
    Ray r;
    if (m_lensRadius <= 0) {
        r.o = m_from;
        r.d = normalize(d);
        return r;
    }
    // Thin lens: every ray through the lens point converges on the focal plane.
    Vec3f focus = m_from + d * m_focusDistance;
    Vec2f l = sampleConcentricDisk(uLens);
    Vec3f o = m_from + m_right * (l.x * m_lensRadius) + m_up * (l.y * m_lensRadius);
    r.o = o;
    r.d = normalize(focus - o);
    return r;
}

} // namespace gpm
