// causticRegion, projectToPixel and gemMask moved unchanged from cli/cmd_reproduce.cpp.
#include "experiments/caustic_region.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace gpm {

std::optional<Mask> causticRegion(const Image& im, bool largestPart) {
    Image c = aovImage(im, "caustic");
    if (c.pixels.empty()) return std::nullopt;
    std::vector<float> l;
    for (auto& p : c.pixels) l.push_back(luminance(p));
    std::sort(l.begin(), l.end());
    double p999 = l[size_t(0.999 * double(l.size() - 1))];
    if (!(p999 > 0)) return std::nullopt;
    Mask m = thresholdMask(c, 0.05 * p999);
    if (!largestPart) return m;
    std::vector<int> part(m.inside.size(), -1);
    std::vector<size_t> stack, best;
    double bestFlux = -1;
    for (size_t seed = 0; seed < m.inside.size(); ++seed) {
        if (!m.inside[seed] || part[seed] >= 0) continue;
        std::vector<size_t> members;
        double flux = 0;
        stack = {seed};
        part[seed] = int(seed);
        while (!stack.empty()) {
            size_t i = stack.back();
            stack.pop_back();
            members.push_back(i);
            flux += luminance(c.pixels[i]);
            int x = int(i % size_t(m.width)), y = int(i / size_t(m.width));
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= m.width || ny >= m.height) continue;
                    size_t j = size_t(ny) * m.width + nx;
                    if (m.inside[j] && part[j] < 0) part[j] = int(seed), stack.push_back(j);
                }
        }
        if (flux > bestFlux) bestFlux = flux, best = std::move(members);
    }
    std::fill(m.inside.begin(), m.inside.end(), 0);
    for (size_t i : best) m.inside[i] = 1;
    return m;
}

Vec2f projectToPixel(const CameraDesc& c, int w, int h, Vec3f p) {
    Vec3f fwd = normalize(c.to - c.from), right = normalize(cross(fwd, c.up)),
          up = cross(right, fwd);
    Vec3f d = p - c.from;
    float z = dot(d, fwd), t = std::tan(c.fov * float(M_PI) / 360.0f);
    float nx = dot(d, right) / z / t, ny = dot(d, up) / z / t;
    return {w * 0.5f + nx * h * 0.5f, h * 0.5f - ny * h * 0.5f};
}

Mask gemMask(const SceneDesc& s, int w, int h, int grow) {
    Mask m{w, h, std::vector<uint8_t>(size_t(w) * h, 0)};
    for (const ObjectDesc& o : s.objects) {
        if (o.type != ObjectType::Gem || !o.mesh) continue;
        for (const auto& t : o.mesh->triangles) {
            Vec2f p[3];
            for (int k = 0; k < 3; ++k)
                p[k] = projectToPixel(s.camera, w, h, o.mesh->positions[t[k]]);
            float area =
                (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
            if (area == 0) continue;
            int x0 = std::max(0, int(std::floor(std::min({p[0].x, p[1].x, p[2].x}))) - grow);
            int x1 = std::min(w - 1, int(std::ceil(std::max({p[0].x, p[1].x, p[2].x}))) + grow);
            int y0 = std::max(0, int(std::floor(std::min({p[0].y, p[1].y, p[2].y}))) - grow);
            int y1 = std::min(h - 1, int(std::ceil(std::max({p[0].y, p[1].y, p[2].y}))) + grow);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    // Inside the triangle grown by `grow`: each edge function, over the edge's
                    // length, is a signed distance.
                    Vec2f q{x + 0.5f, y + 0.5f};
                    bool in = true;
                    for (int k = 0; k < 3 && in; ++k) {
                        Vec2f a = p[k], b = p[(k + 1) % 3];
                        float e = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) *
                                  (area > 0 ? 1.0f : -1.0f);
                        float len = std::hypot(b.x - a.x, b.y - a.y);
                        in = len == 0 || e / len >= -float(grow);
                    }
                    if (in) m.inside[size_t(y) * w + x] = 1;
                }
        }
    }
    return m;
}

std::optional<Mask> floorCausticRegion(const Image& reference, const SceneDesc& s, int grow) {
    auto reg = causticRegion(reference, false);
    if (!reg) return std::nullopt;
    Mask gems = gemMask(s, reference.width, reference.height, grow);
    for (size_t i = 0; i < reg->inside.size(); ++i)
        if (gems.inside[i]) reg->inside[i] = 0;
    return reg;
}

} // namespace gpm
