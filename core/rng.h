// Counter-based random streams: a PCG32 generator whose state is a hash of (seed, a, b), so pixel
// (x, y) sample s, or photon i, always draws the same numbers whatever thread runs it.
#pragma once

#include "core/math.h"

#include <cstdint>

namespace gpm {

// SplitMix64 finaliser (Steele et al. 2014): a bijective 64-bit mix used to key streams.
inline uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// PCG32 (O'Neill 2014, XSH-RR output) keyed by (seed, a, b). Typical keys: (seed, pixel index,
// sample index) for camera paths, (seed, photon index, stream tag) for photons.
class Rng {
public:
    Rng() : Rng(0, 0, 0) {}
    Rng(uint64_t seed, uint64_t a, uint64_t b = 0) {
        uint64_t k = mix64(seed ^ mix64(a ^ mix64(b + 0x632be59bd9b4e019ull)));
        m_inc = (mix64(k + 0x2545f4914f6cdd1dull) << 1u) | 1u; // stream selector must be odd
        m_state = 0;
        next();
        m_state += k;
        next();
    }
    uint32_t next() {
        uint64_t old = m_state;
        m_state = old * 6364136223846793005ull + m_inc;
        uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    // Uniform in [0, 1): 24 random mantissa bits, never returns 1.
    float uniform() { return float(next() >> 8) * 0x1p-24f; }
    Vec2f uniform2() {
        float a = uniform();
        return {a, uniform()};
    }
    // Uniform integer in [0, n) (Lemire's multiply-shift; bias < 2^-32 n, irrelevant here).
    uint32_t uniformInt(uint32_t n) { return uint32_t((uint64_t(next()) * n) >> 32); }

private:
    uint64_t m_state = 0;
    uint64_t m_inc = 1;
};

} // namespace gpm
