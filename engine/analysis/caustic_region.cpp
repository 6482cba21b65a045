// Moved unchanged from cli/cmd_reproduce.cpp.
#include "engine/analysis/caustic_region.h"

#include <algorithm>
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

} // namespace gpm
