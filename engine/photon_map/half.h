// IEEE binary16 conversion for photon power. Photon power is stored relative to its map's power
// scale, so values sit near 1 and half precision (11-bit mantissa, 0.05 % relative error) is far
// below Monte Carlo noise. Two paths with the same bits for every non-NaN value (the tests
// HalfFloat.F16cMatchesPortableOnEvery*): a portable one, and x86's F16C instructions, chosen
// once at start-up by CPUID for encoding. NaNs stay NaNs on both, with different payloads: the
// portable path drops a float NaN's payload, F16C keeps its top bits; half to float, F16C quiets a
// signalling NaN.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__x86_64__)
#include "core/cpu_features.h"

#include <immintrin.h>
#define GPM_HALF_F16C 1
#endif

namespace gpm {

// The portable conversion: IEEE round to nearest even, subnormals kept, overflow to inf (from
// 65520 up, as IEEE rounds); a NaN becomes the quiet NaN 0x7e00 with its sign.
inline uint16_t floatToHalfPortable(float f) {
    uint32_t x;
    std::memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t absx = x & 0x7fffffffu;
    if (absx >= 0x7f800000u) return uint16_t(sign | 0x7c00u | (absx > 0x7f800000u ? 0x200u : 0u));
    if (absx >= 0x477ff000u) return uint16_t(sign | 0x7c00u); // rounds to >= 65520: inf
    if (absx < 0x38800000u) {                                 // below the smallest normal half
        if (absx < 0x33000000u) return uint16_t(sign);        // < 2^-25: rounds to zero
        uint32_t e = absx >> 23;
        uint32_t m = (absx & 0x7fffffu) | 0x800000u;
        uint32_t shift = 126 - e; // 14..24
        uint32_t h = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1);
        uint32_t half = 1u << (shift - 1);
        if (rem > half || (rem == half && (h & 1u))) ++h;
        return uint16_t(sign | h);
    }
    uint32_t h = ((absx >> 13) - (112u << 10));
    uint32_t rem = absx & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;
    return uint16_t(sign | h);
}

inline float halfToFloatPortable(uint16_t h) {
    uint32_t sign = uint32_t(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu;
    uint32_t m = h & 0x3ffu;
    uint32_t x;
    if (e == 0) {
        if (m == 0) {
            x = sign;
        } else { // subnormal half: normalise
            int shift = 0;
            while (!(m & 0x400u)) {
                m <<= 1;
                ++shift;
            }
            m &= 0x3ffu;
            x = sign | (uint32_t(113 - shift) << 23) | (m << 13);
        }
    } else if (e == 31) {
        x = sign | 0x7f800000u | (m << 13);
    } else {
        x = sign | ((e + 112u) << 23) | (m << 13);
    }
    float f;
    std::memcpy(&f, &x, 4);
    return f;
}

#ifdef GPM_HALF_F16C
// The F16C path (round to nearest even by the immediate, whatever MXCSR says). Functions of this
// target are not inlined into callers built without it, so each use is a call: encoding a
// photon's three channels in one call is several times faster than the portable conversion, but
// decoding through calls is no faster than the inlined portable decode (photon_bench
// BM_PhotonPower*), so power is encoded by F16C and decoded portably; halfToFloatF16c is the
// hardware reference the tests check the portable decode against.
__attribute__((target("f16c"))) inline uint16_t floatToHalfF16c(float f) {
    return uint16_t(_cvtss_sh(f, _MM_FROUND_TO_NEAREST_INT));
}
__attribute__((target("f16c"))) inline float halfToFloatF16c(uint16_t h) {
    return _cvtsh_ss(h);
}
__attribute__((target("f16c"))) inline void floatsToHalves3F16c(const float f[3], uint16_t out[3]) {
    const __m128i h = _mm_cvtps_ph(_mm_setr_ps(f[0], f[1], f[2], 0.0f), _MM_FROUND_TO_NEAREST_INT);
    const uint64_t bits = uint64_t(_mm_cvtsi128_si64(h));
    std::memcpy(out, &bits, 6);
}
// n floats to halves, eight at a time (the exhaustive test's hardware side).
__attribute__((target("f16c,avx"))) inline void floatsToHalvesF16c(const float* f, uint16_t* out,
                                                                   size_t n) {
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                         _mm256_cvtps_ph(_mm256_loadu_ps(f + i), _MM_FROUND_TO_NEAREST_INT));
    for (; i < n; ++i) out[i] = floatToHalfF16c(f[i]);
}

// Whether this CPU has F16C (core/cpu_features.h): asked once, at static initialisation (false
// before it, which only means the portable path).
inline const bool kCpuHasF16c = kCpu.f16c;
#else
inline constexpr bool kCpuHasF16c = false;
#endif

inline uint16_t floatToHalf(float f) {
#ifdef GPM_HALF_F16C
    if (kCpuHasF16c) return floatToHalfF16c(f);
#endif
    return floatToHalfPortable(f);
}

inline float halfToFloat(uint16_t h) {
    return halfToFloatPortable(h);
}

// A photon's three power channels, in one call on the F16C path.
inline void floatsToHalves3(const float f[3], uint16_t out[3]) {
#ifdef GPM_HALF_F16C
    if (kCpuHasF16c) return floatsToHalves3F16c(f, out);
#endif
    for (int c = 0; c < 3; ++c) out[c] = floatToHalfPortable(f[c]);
}

} // namespace gpm
