// Pass sums in double (a million passes of float pixels keep their last bits) and the standard
// error of their mean.
#include "engine/progressive/pass_accumulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gpm {

PassAccumulator::PassAccumulator(int width, int height, std::vector<std::string> errorLayers)
    : m_width(width), m_height(height), m_errorLayers(std::move(errorLayers)) {}

bool PassAccumulator::hasLayer(const std::string& layer) const {
    return layer.empty() ? m_passes > 0 : m_aovs.count(layer) > 0;
}

void PassAccumulator::accumulate(Layer& l, const std::vector<Vec3f>& px, bool squares) {
    if (l.sum.empty()) l.sum.assign(px.size() * 3, 0.0);
    if (squares && l.sumSq.empty()) l.sumSq.assign(px.size() * 3, 0.0);
    for (size_t i = 0; i < px.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = double(px[i][c]);
            l.sum[3 * i + size_t(c)] += v;
            if (squares) l.sumSq[3 * i + size_t(c)] += v * v;
        }
}

void PassAccumulator::add(const Image& pass) {
    const size_t n = size_t(m_width) * size_t(m_height);
    if (pass.width != m_width || pass.height != m_height || pass.pixels.size() != n)
        throw std::invalid_argument("PassAccumulator: pass image is " + std::to_string(pass.width) +
                                    "x" + std::to_string(pass.height) + ", expected " +
                                    std::to_string(m_width) + "x" + std::to_string(m_height));
    if (m_passes > 0 && pass.aovs.size() != m_aovs.size())
        throw std::invalid_argument("PassAccumulator: pass has other AOV layers than the first");
    for (const auto& [name, layer] : pass.aovs) {
        if (layer.size() != n)
            throw std::invalid_argument("PassAccumulator: AOV \"" + name + "\" has the wrong size");
        if (m_passes > 0 && !m_aovs.count(name))
            throw std::invalid_argument("PassAccumulator: AOV \"" + name + "\" is new");
    }
    accumulate(m_image, pass.pixels, true);
    for (const auto& [name, layer] : pass.aovs) {
        const bool squares =
            std::find(m_errorLayers.begin(), m_errorLayers.end(), name) != m_errorLayers.end();
        accumulate(m_aovs[name], layer, squares);
    }
    ++m_passes;
}

Image PassAccumulator::mean() const {
    if (m_passes == 0) return {};
    Image img(m_width, m_height);
    const double inv = 1.0 / double(m_passes);
    auto fill = [&](const Layer& l, std::vector<Vec3f>& out) {
        out.resize(size_t(m_width) * size_t(m_height));
        for (size_t i = 0; i < out.size(); ++i)
            out[i] = Vec3f(float(l.sum[3 * i] * inv), float(l.sum[3 * i + 1] * inv),
                           float(l.sum[3 * i + 2] * inv));
    };
    fill(m_image, img.pixels);
    for (const auto& [name, l] : m_aovs) fill(l, img.aovs[name]);
    return img;
}

PassError PassAccumulator::errorOf(const Layer& l) const {
    PassError e;
    if (m_passes < 2 || l.sumSq.empty()) return e;
    const double n = double(m_passes);
    // Per channel value: the sample variance across passes over n is the variance of the mean.
    double var = 0, level = 0;
    for (size_t i = 0; i < l.sum.size(); ++i) {
        const double m = l.sum[i] / n;
        const double s2 = std::max(0.0, (l.sumSq[i] - l.sum[i] * m) / (n - 1));
        var += s2 / n;
        level += std::abs(m);
    }
    const double count = double(std::max<size_t>(1, l.sum.size()));
    e.rmse = std::sqrt(var / count);
    e.relativeRmse = level > 0 ? e.rmse / (level / count) : 0.0;
    e.known = true;
    return e;
}

PassError PassAccumulator::error(const std::string& layer) const {
    if (layer.empty()) return errorOf(m_image);
    auto it = m_aovs.find(layer);
    return it == m_aovs.end() ? PassError{} : errorOf(it->second);
}

} // namespace gpm
