// Piecewise-constant 1D and 2D distributions (see distribution.h).
#include "core/distribution.h"

#include <algorithm>
#include <cmath>

namespace gpm {

Distribution1D::Distribution1D(const float* f, size_t n) : m_func(n), m_cdf(n + 1) {
    for (size_t i = 0; i < n; ++i) m_func[i] = std::isfinite(f[i]) && f[i] > 0 ? f[i] : 0.0f;
    m_cdf[0] = 0;
    for (size_t i = 0; i < n; ++i) m_cdf[i + 1] = m_cdf[i] + double(m_func[i]) / double(n);
    m_integral = m_cdf[n];
    if (m_integral <= 0) {
        for (size_t i = 1; i <= n; ++i) m_cdf[i] = double(i) / double(n);
    } else {
        for (size_t i = 1; i <= n; ++i) m_cdf[i] /= m_integral;
    }
    if (n > 0) m_cdf[n] = 1.0;
}

float Distribution1D::sample(float u, float& pdf, size_t& cell) const {
    const size_t n = m_func.size();
    if (n == 0) {
        pdf = 0;
        cell = 0;
        return 0;
    }
    // The cell whose CDF interval holds u; zero-width cells (f = 0) are never chosen.
    auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), double(u));
    size_t i = size_t(std::clamp<ptrdiff_t>(it - m_cdf.begin() - 1, 0, ptrdiff_t(n) - 1));
    while (i + 1 < n && m_cdf[i + 1] <= m_cdf[i]) ++i;
    while (i > 0 && m_cdf[i + 1] <= m_cdf[i]) --i;
    cell = i;
    double width = m_cdf[i + 1] - m_cdf[i];
    double du = width > 0 ? (double(u) - m_cdf[i]) / width : 0.5;
    // Off the cell's edges by a thousandth of its width, so a sample mapped elsewhere (an
    // environment map's direction) and back lands in the same cell despite rounding.
    du = std::clamp(du, 1e-3, 1.0 - 1e-3);
    pdf = m_integral > 0 ? float(m_func[i] / m_integral) : 1.0f;
    return float((double(i) + du) / double(n));
}

float Distribution1D::pdf(float x) const {
    const size_t n = m_func.size();
    if (n == 0) return 0;
    size_t i = size_t(std::clamp<long>(long(x * float(n)), 0, long(n) - 1));
    return m_integral > 0 ? float(m_func[i] / m_integral) : 1.0f;
}

float Distribution1D::probability(size_t cell) const {
    const size_t n = m_func.size();
    if (cell >= n) return 0;
    return m_integral > 0 ? float(double(m_func[cell]) / (m_integral * double(n)))
                          : 1.0f / float(n);
}

Distribution2D::Distribution2D(const float* f, size_t width, size_t height)
    : m_width(width), m_height(height) {
    m_rows.reserve(height);
    std::vector<float> rowIntegral(height);
    for (size_t y = 0; y < height; ++y) {
        m_rows.emplace_back(f + y * width, width);
        rowIntegral[y] = float(m_rows.back().integral());
    }
    m_marginal = Distribution1D(rowIntegral.data(), height);
}

Vec2f Distribution2D::sample(const Vec2f& u, float& pdf) const {
    float pdfY = 0, pdfX = 0;
    size_t row = 0, col = 0;
    float y = m_marginal.sample(u.y, pdfY, row);
    if (m_rows.empty() || m_marginal.integral() <= 0) {
        pdf = 0; // nothing to sample: the caller sees an invalid sample
        return {0, 0};
    }
    float x = m_rows[row].sample(u.x, pdfX, col);
    pdf = pdfX * pdfY;
    return {x, y};
}

float Distribution2D::pdf(const Vec2f& p) const {
    if (m_rows.empty() || m_marginal.integral() <= 0) return 0;
    size_t row = size_t(std::clamp<long>(long(p.y * float(m_height)), 0, long(m_height) - 1));
    size_t col = size_t(std::clamp<long>(long(p.x * float(m_width)), 0, long(m_width) - 1));
    return float(m_rows[row].value(col) / m_marginal.integral());
}

size_t Distribution2D::bytes() const {
    // Per cell a float value and a double CDF entry, in every row and the marginal.
    return (m_width + 1) * m_height * (sizeof(float) + sizeof(double)) +
           (m_height + 1) * (sizeof(float) + sizeof(double));
}

} // namespace gpm
