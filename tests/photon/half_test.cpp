// The two binary16 paths of photon power (engine/photon_map/half.h): F16C must give the portable
// conversion's bits for every non-NaN float and every non-NaN half, and both must round as IEEE
// does (to nearest even, overflow to infinity).
#include "engine/photon_map/half.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

using namespace gpm;

namespace {
bool floatIsNan(uint32_t bits) {
    return (bits & 0x7f800000u) == 0x7f800000u && (bits & 0x7fffffu) != 0;
}
bool halfIsNan(uint16_t h) {
    return (h & 0x7c00u) == 0x7c00u && (h & 0x3ffu) != 0;
}
float floatOf(uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
}
uint32_t bitsOf(float f) {
    uint32_t b;
    std::memcpy(&b, &f, 4);
    return b;
}
} // namespace

TEST(HalfFloat, PortableRoundsAsIeee) {
    EXPECT_EQ(floatToHalfPortable(65504.0f), 0x7bffu);  // the largest half
    EXPECT_EQ(floatToHalfPortable(65519.99f), 0x7bffu); // below the halfway point to 65536
    EXPECT_EQ(floatToHalfPortable(65520.0f), 0x7c00u);  // halfway, rounds to even: infinity
    EXPECT_EQ(floatToHalfPortable(-1e9f), 0xfc00u);
    EXPECT_EQ(floatToHalfPortable(std::ldexp(1.0f, -25)), 0u); // halfway to the least subnormal
    EXPECT_EQ(floatToHalfPortable(std::nextafter(std::ldexp(1.0f, -25), 1.0f)), 1u);
    EXPECT_EQ(floatToHalfPortable(1.0f + std::ldexp(1.0f, -11)), 0x3c00u);     // tie to even (down)
    EXPECT_EQ(floatToHalfPortable(1.0f + 3 * std::ldexp(1.0f, -11)), 0x3c02u); // tie to even (up)
    EXPECT_EQ(floatToHalfPortable(NAN) & 0x7fffu, 0x7e00u);
}

TEST(HalfFloat, F16cMatchesPortableOnEveryFloat) {
#ifndef GPM_HALF_F16C
    GTEST_SKIP() << "no F16C path on this architecture";
#else
    if (!kCpuHasF16c) GTEST_SKIP() << "this CPU has no F16C";
    // Every bit pattern in blocks of 2^16 (the sanitizer build: every 61st block, a full pass
    // there would take minutes), eight at a time on the hardware side.
    const uint32_t blockStride = test::sanitized() ? 61 : 1;
    std::atomic<uint64_t> checked{0}, mismatches{0}, nanMismatches{0};
    std::atomic<uint32_t> firstBad{0};
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, 65536u / blockStride), [&](const auto& r) {
        std::vector<float> in(65536);
        std::vector<uint16_t> hw(65536);
        uint64_t n = 0, bad = 0, badNan = 0;
        for (uint32_t blk = r.begin(); blk != r.end(); ++blk) {
            const uint32_t hi = (blk * blockStride) << 16;
            for (uint32_t lo = 0; lo < 65536u; ++lo) in[lo] = floatOf(hi | lo);
            floatsToHalvesF16c(in.data(), hw.data(), in.size());
            if ((hi & 0x7f800000u) == 0x7f800000u) { // infinity and NaNs
                for (uint32_t lo = 0; lo < 65536u; ++lo) {
                    const uint16_t sw = floatToHalfPortable(in[lo]);
                    if (floatIsNan(hi | lo)) { // both NaN, of the input's sign
                        badNan +=
                            !(halfIsNan(sw) && halfIsNan(hw[lo]) && (sw >> 15) == (hw[lo] >> 15));
                        continue;
                    }
                    ++n;
                    if (sw != hw[lo] && bad++ == 0) firstBad = hi | lo;
                }
                continue;
            }
            // A block of finite floats: a branch-free count, the culprit only if there is one.
            uint32_t diff = 0;
            for (uint32_t lo = 0; lo < 65536u; ++lo) diff += floatToHalfPortable(in[lo]) != hw[lo];
            n += 65536;
            if (diff && bad == 0)
                for (uint32_t lo = 0; lo < 65536u; ++lo)
                    if (floatToHalfPortable(in[lo]) != hw[lo]) {
                        firstBad = hi | lo;
                        break;
                    }
            bad += diff;
        }
        checked += n, mismatches += bad, nanMismatches += badNan;
    });
    std::printf("float to half: %llu non-NaN floats checked\n", (unsigned long long)checked.load());
    EXPECT_EQ(mismatches.load(), 0u) << "first differing float bits 0x" << std::hex << firstBad;
    EXPECT_EQ(nanMismatches.load(), 0u);
    EXPECT_EQ(checked.load(), test::sanitized() ? checked.load() : 0xff000000ull + 2);
    // The single conversions and the photon's packed three channels agree with it too.
    for (float f : {0.0f, -0.0f, 1.0f, 65520.0f, 1e-7f, -3.5e-5f, 0.333f, INFINITY}) {
        EXPECT_EQ(floatToHalfF16c(f), floatToHalfPortable(f)) << f;
        const float three[3] = {f, -f, f * 0.5f};
        uint16_t packed[3];
        floatsToHalves3F16c(three, packed);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(packed[c], floatToHalfPortable(three[c])) << f;
    }
#endif
}

TEST(HalfFloat, F16cMatchesPortableOnEveryHalf) {
#ifndef GPM_HALF_F16C
    GTEST_SKIP() << "no F16C path on this architecture";
#else
    if (!kCpuHasF16c) GTEST_SKIP() << "this CPU has no F16C";
    uint32_t nans = 0;
    for (uint32_t h = 0; h < 65536u; ++h) {
        const float sw = halfToFloatPortable(uint16_t(h)), hw = halfToFloatF16c(uint16_t(h));
        if (halfIsNan(uint16_t(h))) { // F16C quiets a signalling NaN; both stay NaN
            ASSERT_TRUE(std::isnan(sw) && std::isnan(hw)) << h;
            ++nans;
            continue;
        }
        ASSERT_EQ(bitsOf(sw), bitsOf(hw)) << "half 0x" << std::hex << h;
    }
    EXPECT_EQ(nans, 2u * 1023u);
#endif
}
