// The latitude-longitude environment map: texels, their luminance distribution and the
// direction ↔ texel mapping (see environment_map.h).
#include "engine/lights/environment_map.h"

#include "core/image_file.h"
#include "engine/spectral/spectrum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gpm {

namespace {

constexpr float kTwoPi = 2.0f * kPi;

// sin θ at the centre of row y: the solid angle a texel of that row spans is proportional to it.
float rowSin(int y, int height) {
    return std::sin(kPi * (float(y) + 0.5f) / float(height));
}

} // namespace

EnvironmentMap::EnvironmentMap(int width, int height, std::vector<Vec3f> texels,
                               const Mat4& rotation)
    : m_width(width), m_height(height), m_texels(std::move(texels)) {
    if (width <= 0 || height <= 0 || m_texels.size() != size_t(width) * size_t(height))
        throw std::invalid_argument("environment map: texel count does not match its size");
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m_rot[r * 3 + c] = float(rotation.m[size_t(r * 4 + c)]);
    std::vector<float> weight(m_texels.size());
    const double texelSolidAngle = double(kTwoPi) * kPi / (double(width) * height); // / sin θ
    double sum[3] = {0, 0, 0};
    for (int y = 0; y < height; ++y) {
        const float s = rowSin(y, height);
        for (int x = 0; x < width; ++x) {
            Vec3f& t = m_texels[size_t(y) * width + x];
            for (int k = 0; k < 3; ++k)
                if (!std::isfinite(t[k]) || t[k] < 0) {
                    t = Vec3f(std::isfinite(t.x) && t.x > 0 ? t.x : 0,
                              std::isfinite(t.y) && t.y > 0 ? t.y : 0,
                              std::isfinite(t.z) && t.z > 0 ? t.z : 0);
                    ++m_repaired;
                    break;
                }
            // Luminance decides where samples go (> 0 whenever any channel is: Rec.709 weights).
            weight[size_t(y) * width + x] = luminance(t) * s;
            for (int k = 0; k < 3; ++k) sum[k] += double(t[k]) * s * texelSolidAngle;
        }
    }
    m_integral = Vec3f(float(sum[0]), float(sum[1]), float(sum[2]));
    m_distribution = Distribution2D(weight.data(), size_t(width), size_t(height));
}

EnvironmentMap EnvironmentMap::load(const std::string& path, const Mat4& rotation) {
    ImageFile file;
    try {
        file = readImageFile(path);
    } catch (const ImagePluginError&) {
        throw;
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string("environment map: ") + e.what());
    }
    const int w = file.width, h = file.height, nc = file.channels;
    if (w < 2 || h < 1 || nc < 1)
        throw std::runtime_error("environment map " + path + " has no pixels");
    const std::vector<float>& data = file.pixels;
    std::vector<Vec3f> texels(size_t(w) * size_t(h));
    for (size_t i = 0; i < texels.size(); ++i) {
        const float* p = &data[i * size_t(nc)];
        texels[i] = nc >= 3 ? Vec3f(p[0], p[1], p[2]) : Vec3f(p[0], p[0], p[0]);
    }
    return EnvironmentMap(w, h, std::move(texels), rotation);
}

Vec2f EnvironmentMap::directionToUv(const Vec3f& d) {
    float phi = std::atan2(d.x, -d.z); // (−π, π]
    if (phi < 0) phi += kTwoPi;
    float u = phi / kTwoPi;
    // θ from atan2, not acos(y): acos loses precision near the poles, where the pdf's 1/sin θ
    // needs it most.
    float v = std::atan2(std::sqrt(d.x * d.x + d.z * d.z), d.y) / kPi;
    return {u >= 1.0f ? 0.0f : u, std::min(v, std::nextafter(1.0f, 0.0f))};
}

Vec3f EnvironmentMap::uvToDirection(const Vec2f& uv) {
    float phi = kTwoPi * uv.x, theta = kPi * uv.y;
    float st = std::sin(theta);
    return {st * std::sin(phi), std::cos(theta), -st * std::cos(phi)};
}

Vec3f EnvironmentMap::toMap(const Vec3f& d) const {
    const float* r = m_rot; // the inverse of a rotation is its transpose
    return {r[0] * d.x + r[3] * d.y + r[6] * d.z, r[1] * d.x + r[4] * d.y + r[7] * d.z,
            r[2] * d.x + r[5] * d.y + r[8] * d.z};
}

Vec3f EnvironmentMap::toWorld(const Vec3f& d) const {
    const float* r = m_rot;
    return {r[0] * d.x + r[1] * d.y + r[2] * d.z, r[3] * d.x + r[4] * d.y + r[5] * d.z,
            r[6] * d.x + r[7] * d.y + r[8] * d.z};
}

size_t EnvironmentMap::texelIndex(const Vec2f& uv) const {
    int x = std::clamp(int(uv.x * float(m_width)), 0, m_width - 1);
    int y = std::clamp(int(uv.y * float(m_height)), 0, m_height - 1);
    return size_t(y) * size_t(m_width) + size_t(x);
}

Vec3f EnvironmentMap::radiance(const Vec3f& worldDir) const {
    if (m_texels.empty()) return {0, 0, 0};
    return m_texels[texelIndex(directionToUv(toMap(worldDir)))];
}

Vec3f EnvironmentMap::sample(const Vec2f& u, float& pdf, Vec3f& rgb) const {
    pdf = 0;
    rgb = Vec3f(0, 0, 0);
    if (m_texels.empty()) return {0, 1, 0};
    float pdfUv = 0;
    Vec2f uv = m_distribution.sample(u, pdfUv);
    if (!(pdfUv > 0)) return {0, 1, 0};
    // pdf and radiance by the same lookup the integrators make for this direction, so next-event
    // samples and MIS weights agree to the last bit (the sampler keeps uv off the texel edges).
    Vec3f d = toWorld(uvToDirection(uv));
    rgb = lookup(d, pdf);
    return d;
}

Vec3f EnvironmentMap::lookup(const Vec3f& worldDir, float& pdf) const {
    pdf = 0;
    if (m_texels.empty()) return {0, 0, 0};
    const Vec2f uv = directionToUv(toMap(worldDir));
    const float st = std::sin(kPi * uv.y);
    if (st > 0) pdf = m_distribution.pdf(uv) / (2.0f * kPi * kPi * st);
    return m_texels[texelIndex(uv)];
}

float EnvironmentMap::pdf(const Vec3f& worldDir) const {
    if (m_texels.empty()) return 0;
    Vec2f uv = directionToUv(toMap(worldDir));
    float st = std::sin(kPi * uv.y);
    if (st <= 0) return 0;
    return m_distribution.pdf(uv) / (2.0f * kPi * kPi * st);
}

size_t EnvironmentMap::bytes() const {
    return m_texels.size() * sizeof(Vec3f) + m_distribution.bytes();
}

} // namespace gpm
