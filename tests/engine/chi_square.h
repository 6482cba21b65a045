// Pearson's chi-square test for the sampling tests (materials, environment maps).
#pragma once

#include <cmath>
#include <vector>

namespace gpm::test {

// p-value of a chi-square statistic with k degrees of freedom (Wilson-Hilferty approximation).
inline double chiSquarePValue(double x, int k) {
    if (k <= 0) return 1.0;
    double z = (std::cbrt(x / k) - (1.0 - 2.0 / (9.0 * k))) / std::sqrt(2.0 / (9.0 * k));
    return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// Pearson chi-square with low-expectation bins pooled (as pbrt's test does); returns the p-value.
inline double chiSquareTest(const std::vector<double>& observed,
                            const std::vector<double>& expected, int* dof = nullptr) {
    double chi = 0, pooledO = 0, pooledE = 0;
    int k = 0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < 5) {
            pooledO += observed[i];
            pooledE += expected[i];
            continue;
        }
        chi += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
        ++k;
    }
    if (pooledE >= 5) {
        chi += (pooledO - pooledE) * (pooledO - pooledE) / pooledE;
        ++k;
    }
    if (dof) *dof = k - 1;
    return chiSquarePValue(chi, k - 1);
}

} // namespace gpm::test
