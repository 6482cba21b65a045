// Small vector, matrix and frame types shared by sceneformat and engine (header only).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gpm {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 0.31830988618379067154f;

template <typename T> struct Vec3T {
    T x = 0, y = 0, z = 0;
    constexpr Vec3T() = default;
    constexpr Vec3T(T a, T b, T c) : x(a), y(b), z(c) {}
    constexpr explicit Vec3T(T v) : x(v), y(v), z(v) {}
    template <typename U>
    constexpr explicit Vec3T(const Vec3T<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

    constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr Vec3T operator+(const Vec3T& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3T operator-(const Vec3T& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3T operator*(const Vec3T& o) const { return {x * o.x, y * o.y, z * o.z}; }
    constexpr Vec3T operator/(const Vec3T& o) const { return {x / o.x, y / o.y, z / o.z}; }
    constexpr Vec3T operator*(T s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3T operator/(T s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3T operator-() const { return {-x, -y, -z}; }
    constexpr Vec3T& operator+=(const Vec3T& o) { x += o.x; y += o.y; z += o.z; return *this; }
    constexpr Vec3T& operator-=(const Vec3T& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
    constexpr Vec3T& operator*=(const Vec3T& o) { x *= o.x; y *= o.y; z *= o.z; return *this; }
    constexpr Vec3T& operator*=(T s) { x *= s; y *= s; z *= s; return *this; }
    constexpr Vec3T& operator/=(T s) { x /= s; y /= s; z /= s; return *this; }
    constexpr bool operator==(const Vec3T& o) const { return x == o.x && y == o.y && z == o.z; }
    constexpr bool operator!=(const Vec3T& o) const { return !(*this == o); }
};

using Vec3f = Vec3T<float>;
using Vec3d = Vec3T<double>;

template <typename T> constexpr Vec3T<T> operator*(T s, const Vec3T<T>& v) { return v * s; }
template <typename T> constexpr T dot(const Vec3T<T>& a, const Vec3T<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T> constexpr Vec3T<T> cross(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T> inline T length(const Vec3T<T>& v) { return std::sqrt(dot(v, v)); }
template <typename T> constexpr T lengthSquared(const Vec3T<T>& v) { return dot(v, v); }
template <typename T> inline Vec3T<T> normalize(const Vec3T<T>& v) {
    T l = length(v);
    return l > T(0) ? v / l : Vec3T<T>(0, 0, 0);
}
template <typename T> constexpr Vec3T<T> vmin(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
template <typename T> constexpr Vec3T<T> vmax(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
template <typename T> constexpr Vec3T<T> vabs(const Vec3T<T>& a) {
    return {std::abs(a.x), std::abs(a.y), std::abs(a.z)};
}
template <typename T> constexpr T maxComponent(const Vec3T<T>& a) {
    return std::max(a.x, std::max(a.y, a.z));
}
template <typename T> inline bool isFinite(const Vec3T<T>& a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

struct Vec2f {
    float x = 0, y = 0;
    constexpr Vec2f() = default;
    constexpr Vec2f(float a, float b) : x(a), y(b) {}
    constexpr Vec2f operator+(const Vec2f& o) const { return {x + o.x, y + o.y}; }
    constexpr Vec2f operator-(const Vec2f& o) const { return {x - o.x, y - o.y}; }
    constexpr Vec2f operator*(float s) const { return {x * s, y * s}; }
};
constexpr float dot(const Vec2f& a, const Vec2f& b) { return a.x * b.x + a.y * b.y; }
constexpr float cross(const Vec2f& a, const Vec2f& b) { return a.x * b.y - a.y * b.x; }

// Orthonormal frame around a unit normal (Duff et al. 2017, branchless).
struct Frame {
    Vec3f s, t, n;
    Frame() = default;
    explicit Frame(const Vec3f& normal) : n(normal) {
        float sign = std::copysign(1.0f, n.z);
        float a = -1.0f / (sign + n.z);
        float b = n.x * n.y * a;
        s = Vec3f(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
        t = Vec3f(b, sign + n.y * n.y * a, -n.y);
    }
    Vec3f toLocal(const Vec3f& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
    Vec3f toWorld(const Vec3f& v) const { return s * v.x + t * v.y + n * v.z; }
};

// Row-major 4x4 affine transform in double precision (scene-building only, never per ray).
struct Mat4 {
    std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    static Mat4 identity() { return {}; }
    static Mat4 translate(const Vec3d& t) {
        Mat4 r;
        r.m[3] = t.x; r.m[7] = t.y; r.m[11] = t.z;
        return r;
    }
    static Mat4 scale(const Vec3d& s) {
        Mat4 r;
        r.m[0] = s.x; r.m[5] = s.y; r.m[10] = s.z;
        return r;
    }
    // Rotation by `degrees` about `axis` (Rodrigues).
    static Mat4 rotate(const Vec3d& axis, double degrees) {
        Vec3d a = normalize(axis);
        double th = degrees * 3.14159265358979323846 / 180.0;
        double c = std::cos(th), s = std::sin(th), t = 1 - c;
        Mat4 r;
        r.m = {t * a.x * a.x + c,       t * a.x * a.y - s * a.z, t * a.x * a.z + s * a.y, 0,
               t * a.x * a.y + s * a.z, t * a.y * a.y + c,       t * a.y * a.z - s * a.x, 0,
               t * a.x * a.z - s * a.y, t * a.y * a.z + s * a.x, t * a.z * a.z + c,       0,
               0,                       0,                       0,                       1};
        return r;
    }
    Mat4 operator*(const Mat4& o) const {
        Mat4 r;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                double s = 0;
                for (int k = 0; k < 4; ++k) s += m[i * 4 + k] * o.m[k * 4 + j];
                r.m[i * 4 + j] = s;
            }
        return r;
    }
    Vec3d point(const Vec3d& p) const {
        return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
    }
    Vec3d vector(const Vec3d& v) const {
        return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[4] * v.x + m[5] * v.y + m[6] * v.z,
                m[8] * v.x + m[9] * v.y + m[10] * v.z};
    }
    double det3() const {
        return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
               m[2] * (m[4] * m[9] - m[5] * m[8]);
    }
    // Normals transform by the inverse transpose of the linear part.
    Vec3d normal(const Vec3d& n) const {
        double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9],
               i = m[10];
        // cofactor matrix = det * inverse transpose
        Vec3d r{(e * i - f * h) * n.x + (f * g - d * i) * n.y + (d * h - e * g) * n.z,
                (c * h - b * i) * n.x + (a * i - c * g) * n.y + (b * g - a * h) * n.z,
                (b * f - c * e) * n.x + (c * d - a * f) * n.y + (a * e - b * d) * n.z};
        return r;
    }
};

// An axis-aligned box; empty until a point is added.
struct Bounds3f {
    static constexpr float kInf = std::numeric_limits<float>::infinity();
    Vec3f lo{kInf, kInf, kInf};
    Vec3f hi{-kInf, -kInf, -kInf};
    void expand(const Vec3f& p) {
        lo = vmin(lo, p);
        hi = vmax(hi, p);
    }
    bool empty() const { return lo.x > hi.x; }
    // Strictly inside (false on the faces, and for NaN).
    bool containsStrictly(const Vec3f& p) const {
        return p.x > lo.x && p.y > lo.y && p.z > lo.z && p.x < hi.x && p.y < hi.y && p.z < hi.z;
    }
    Vec3f center() const { return (lo + hi) * 0.5f; }
    Vec3f diagonal() const { return hi - lo; }
};

} // namespace gpm
