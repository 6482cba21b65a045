// Piecewise-constant distributions over [0,1) and [0,1)², for importance sampling tabulated
// functions such as an environment map's luminance: sample by inverting the CDF, and the
// density of any point, so a sampler and its pdf always agree (pbrt's Distribution1D/2D idea).
#pragma once

#include "core/math.h"

#include <cstddef>
#include <vector>

namespace gpm {

class Distribution1D {
public:
    Distribution1D() = default;
    // f: the function's value on each of n equal cells. Negative and non-finite values count as
    // 0. An all-zero function samples uniformly (and integral() is 0).
    explicit Distribution1D(const float* f, size_t n);

    // x in [0,1) (kept a thousandth of a cell off its edges), its density f(x)/∫f and its cell.
    float sample(float u, float& pdf, size_t& cell) const;
    float pdf(float x) const;
    // The probability that sample() picks `cell` (its share of the sum; 1/n if all are zero).
    float probability(size_t cell) const;
    // ∫₀¹ f = the mean of the cells.
    double integral() const { return m_integral; }
    size_t size() const { return m_func.size(); }
    float value(size_t cell) const { return m_func[cell]; }

private:
    std::vector<float> m_func;
    std::vector<double> m_cdf; // n + 1 entries, 0 … 1
    double m_integral = 0;
};

// f(x, y) on a width × height grid, row-major (row y = cell y of the second coordinate):
// the marginal over rows, then each row's conditional.
class Distribution2D {
public:
    Distribution2D() = default;
    Distribution2D(const float* f, size_t width, size_t height);

    // (x, y) in [0,1)² and its density.
    Vec2f sample(const Vec2f& u, float& pdf) const;
    float pdf(const Vec2f& p) const;
    double integral() const { return m_marginal.integral(); }
    size_t bytes() const;

private:
    std::vector<Distribution1D> m_rows;
    Distribution1D m_marginal;
    size_t m_width = 0, m_height = 0;
};

} // namespace gpm
