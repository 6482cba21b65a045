// What this x86-64 CPU runs beyond the baseline (SSE2), asked once by CPUID. The kernels that use
// more (F16C half floats, AVX plane passes) are compiled for their target alone and chosen at run
// time, so one binary runs everywhere and takes the faster path where it can.
#pragma once

#if defined(__x86_64__)
#include <cpuid.h>
#endif

namespace gpm {

struct CpuFeatures {
    bool avx = false;     // 256-bit vectors, with the OS saving their state
    bool f16c = false;    // half-float conversions (VEX-encoded: needs avx's OS support too)
    bool avx512f = false; // 512-bit vectors and mask registers, with the OS saving their state
};

// CPUID leaf 1 (AVX, F16C, OSXSAVE), leaf 7 (AVX-512 F) and XCR0: VEX- and EVEX-encoded
// instructions need the OS to save the YMM (and opmask and ZMM) state. <cpuid.h>, not
// __builtin_cpu_supports: clang 14 (the fuzz build) does not know the name "f16c".
inline CpuFeatures detectCpuFeatures() {
    CpuFeatures f;
#if defined(__x86_64__)
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return f;
    const bool avx = c & (1u << 28), osxsave = c & (1u << 27), f16c = c & (1u << 29);
    if (!(avx && osxsave)) return f;
    unsigned lo = 0, hi = 0;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    if ((lo & 6u) != 6u) return f; // XMM and YMM state
    f.avx = true;
    f.f16c = f16c;
    // XCR0 bits 5-7: the opmask registers, the upper halves of ZMM0-15, and ZMM16-31.
    if ((lo & 0xe0u) == 0xe0u && __get_cpuid_count(7, 0, &a, &b, &c, &d))
        f.avx512f = b & (1u << 16);
#endif
    return f;
}

// Set at static initialisation (all false before it, which only means the baseline paths).
inline const CpuFeatures kCpu = detectCpuFeatures();

} // namespace gpm
