// The adaptive plan: per-sample moments per pixel, the relative error of each pixel's mean, and a
// deterministic integer split of each pass's sample budget.
#include "engine/progressive/adaptive_sampler.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

namespace gpm {

uint32_t adaptiveWarmupPasses(uint32_t spp) {
    const uint32_t s = std::max<uint32_t>(1, spp);
    return std::max<uint32_t>(2, (8 + s - 1) / s);
}

AdaptiveSampler::AdaptiveSampler(int width, int height, const AdaptiveSettings& settings)
    : m_width(width), m_height(height), m_settings(settings),
      m_warmup(adaptiveWarmupPasses(settings.spp)) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("AdaptiveSampler: empty image");
    m_settings.spp = std::max<uint32_t>(1, m_settings.spp);
    m_settings.maxFactor = std::max<uint32_t>(1, m_settings.maxFactor);
    m_settings.floorShare = std::clamp(m_settings.floorShare, 0.0, 1.0);
    const size_t n = size_t(width) * size_t(height);
    m_count.assign(n, 0);
    m_sum.assign(n, Vec3d(0, 0, 0));
    m_sumSq.assign(n, Vec3d(0, 0, 0));
}

void AdaptiveSampler::add(const PassSamples& s, const Image& img) {
    const size_t n = m_count.size();
    if (s.count.size() != n || s.sumSquares.size() != n || img.pixels.size() != n)
        throw std::invalid_argument("AdaptiveSampler::add: pass is not the image's size");
    for (size_t i = 0; i < n; ++i) {
        const uint32_t c = s.count[i];
        if (c == 0) continue;
        m_count[i] += c;
        const Vec3f& v = img.pixels[i];
        m_sum[i] += Vec3d(double(v.x), double(v.y), double(v.z)) * double(c);
        m_sumSq[i] += s.sumSquares[i];
    }
}

std::vector<double> AdaptiveSampler::relativeErrors() const {
    const size_t n = m_count.size();
    double level = 0;
    for (size_t i = 0; i < n; ++i)
        if (m_count[i] > 0)
            level += (std::abs(m_sum[i].x) + std::abs(m_sum[i].y) + std::abs(m_sum[i].z)) /
                     double(m_count[i]);
    level /= 3.0 * double(n);
    std::vector<double> r(n, std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < n; ++i) {
        const double N = double(m_count[i]);
        if (N < 2) continue;
        double var = 0; // mean over channels of the per-sample variance
        for (int c = 0; c < 3; ++c)
            var += std::max(0.0, (m_sumSq[i][c] - m_sum[i][c] * m_sum[i][c] / N) / (N - 1));
        const double stderrOfMean = std::sqrt(var / 3.0 / N);
        r[i] = level > 0 ? stderrOfMean / level : 0.0;
    }
    return r;
}

PassSamples AdaptiveSampler::plan(uint32_t index) {
    const size_t n = m_count.size();
    const uint32_t spp = m_settings.spp;
    PassSamples out;
    if (index < m_warmup) {
        out.count.assign(n, spp);
        out.total = uint64_t(n) * spp;
        return out;
    }
    ++m_adaptivePasses;
    const std::vector<double> r = relativeErrors();
    // A pixel stops only when its 3x3 neighbourhood is below the target: a rare bright path its
    // own samples missed is often seen by a neighbour's.
    std::vector<char> active(n, 1);
    if (m_settings.target > 0)
        for (int y = 0; y < m_height; ++y)
            for (int x = 0; x < m_width; ++x) {
                double worst = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = x + dx, yy = y + dy;
                        if (xx < 0 || yy < 0 || xx >= m_width || yy >= m_height) continue;
                        worst = std::max(worst, r[size_t(yy) * size_t(m_width) + size_t(xx)]);
                    }
                active[size_t(y) * size_t(m_width) + size_t(x)] = worst > m_settings.target;
            }
    double maxFinite = 0;
    size_t activeCount = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!active[i]) continue;
        ++activeCount;
        if (std::isfinite(r[i])) maxFinite = std::max(maxFinite, r[i]);
    }
    m_converged = n - activeCount;
    out.count.assign(n, 0);
    if (activeCount == 0) return out;

    // Shares: an even floor plus the rest in proportion to the error (a pixel not measured yet
    // counts as the worst measured one).
    const double budget = double(n) * double(spp);
    const double cap = double(m_settings.maxFactor) * double(spp);
    std::vector<double> want(n, 0.0), weight(n, 0.0);
    double weightSum = 0;
    for (size_t i = 0; i < n; ++i)
        if (active[i]) {
            weight[i] = std::isfinite(r[i]) ? r[i] : std::max(maxFinite, 1.0);
            weightSum += weight[i];
        }
    const double even = budget / double(activeCount);
    for (size_t i = 0; i < n; ++i) {
        if (!active[i]) continue;
        want[i] = weightSum > 0 ? m_settings.floorShare * even +
                                      (1 - m_settings.floorShare) * budget * weight[i] / weightSum
                                : even;
    }
    // Water-filling: what the cap cuts off goes to the pixels below it, in proportion to their
    // shares (a few rounds settle it; what is left over is not spent).
    for (int round = 0; round < 8; ++round) {
        double excess = 0, room = 0;
        for (size_t i = 0; i < n; ++i)
            if (want[i] > cap)
                excess += want[i] - cap, want[i] = cap;
            else if (active[i] && want[i] < cap)
                room += want[i];
        if (excess <= 0.5 || room <= 0) break;
        const double grow = 1 + excess / room;
        for (size_t i = 0; i < n; ++i)
            if (active[i] && want[i] < cap) want[i] *= grow;
    }
    // Integers by rounding the running sum: the total is the budget's to one sample, and a pixel
    // with 0.3 samples' share gets one in about every third pixel, deterministically.
    double running = 0;
    uint64_t given = 0;
    for (size_t i = 0; i < n; ++i) {
        running += std::min(want[i], cap);
        const uint64_t upTo = uint64_t(std::llround(running));
        const uint64_t c = std::min<uint64_t>(upTo - std::min(upTo, given), uint64_t(cap));
        out.count[i] = uint32_t(c);
        given += c;
    }
    out.total = given;
    return out;
}

AdaptiveSummary AdaptiveSampler::summary() const {
    AdaptiveSummary s;
    if (m_count.empty()) return s;
    std::vector<uint64_t> sorted = m_count;
    std::sort(sorted.begin(), sorted.end(), std::greater<>());
    for (uint64_t c : sorted) s.total += c;
    s.maxPixel = sorted.front();
    s.minPixel = sorted.back();
    const size_t top = std::max<size_t>(1, (sorted.size() + 99) / 100);
    uint64_t topSum = 0;
    for (size_t i = 0; i < top; ++i) topSum += sorted[i];
    s.top1Share = s.total ? double(topSum) / double(s.total) : 0.0;
    s.convergedPixels = m_converged;
    s.adaptivePasses = m_adaptivePasses;
    return s;
}

std::vector<Vec3f> AdaptiveSampler::countLayer() const {
    std::vector<Vec3f> layer(m_count.size());
    for (size_t i = 0; i < m_count.size(); ++i) layer[i] = Vec3f(float(m_count[i]));
    return layer;
}

} // namespace gpm
