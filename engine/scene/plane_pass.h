// The plane pass of PlaneExit: over a convex solid's facet planes, how far a point lies behind
// the nearest one, and the nearest plane a ray from it runs into. Its own file so the tests can
// hold every kernel to the scalar reference.
#pragma once

#include "core/math.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gpm {

struct ConvexSolid;

// A solid's planes as structure of arrays: plane i is {x : dot(n_i, x) <= offset_i}. The arrays
// are padded to a multiple of kPlaneBlock with planes never ahead and far behind (n = 0, offset
// huge), so every kernel reads whole blocks.
struct PlaneSoa {
    static constexpr size_t kPlaneBlock = 16; // the widest kernel's lanes (AVX-512)
    const float *nx, *ny, *nz, *offset;
    size_t n; // a multiple of kPlaneBlock
};

// A solid's planes in that layout (PlaneExit's storage).
class PlaneArrays {
public:
    PlaneArrays() = default;
    explicit PlaneArrays(const ConvexSolid& solid);
    PlaneSoa soa() const {
        return {m_nx.data(), m_ny.data(), m_nz.data(), m_offset.data(), m_nx.size()};
    }
    Vec3f normal(size_t i) const { return {m_nx[i], m_ny[i], m_nz[i]}; }

private:
    std::vector<float> m_nx, m_ny, m_nz, m_offset;
};

struct PlanePassResult {
    float behind; // min over planes of offset_i - dot(n_i, o)
    float t;      // the smallest offset_i - dot(n_i, o) over dot(n_i, d), over planes with dot > 0
    uint32_t plane; // the lowest plane with that t (UINT32_MAX and t = infinity: none ahead)
};

// Every kernel gives the reference's bits wherever behind >= clearance (the origin inside); below
// it, only `behind` is given (PlaneExit leaves such rays to Embree).
PlanePassResult planePass(const PlaneSoa& planes, const Vec3f& o, const Vec3f& d, float clearance);

// The kernels themselves, for the tests and plane_pass_bench: the scalar reference, SSE2 (four
// planes a step), AVX (eight; only where planePassHasAvx()) and AVX-512 (sixteen; only where
// planePassHasAvx512()). planePass takes the widest the CPU has, the reference off x86-64.
PlanePassResult planePassScalar(const PlaneSoa& planes, const Vec3f& o, const Vec3f& d);
PlanePassResult planePassSse(const PlaneSoa& planes, const Vec3f& o, const Vec3f& d,
                             float clearance);
PlanePassResult planePassAvx(const PlaneSoa& planes, const Vec3f& o, const Vec3f& d,
                             float clearance);
PlanePassResult planePassAvx512(const PlaneSoa& planes, const Vec3f& o, const Vec3f& d,
                                float clearance);
bool planePassHasAvx();
bool planePassHasAvx512();

} // namespace gpm
