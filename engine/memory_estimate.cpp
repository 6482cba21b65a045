// The memory estimate from the engine's own record sizes.
#include "engine/memory_estimate.h"

#include "core/math.h"
#include "engine/lights/studio.h"
#include "engine/photon_map/photon.h"

namespace gpm {
namespace {

// Per triangle: positions, indices, facet ids and Embree's BVH nodes (measured on the brilliant
// and the bunny, rounded up).
constexpr uint64_t kBytesPerTriangle = 160;
// Per caustic photon in gpm: its history (light and facet words with their offset), its group and
// cluster ids and its share of the group boundaries and grid (rounded up from the brilliant).
constexpr uint64_t kGroupingBytesPerCausticPhoton = 96;
constexpr uint64_t kProcessBytes = 64ull << 20;

} // namespace

uint64_t estimateMemoryBytes(const SceneDesc& s) {
    const uint64_t pixels = uint64_t(s.render.width) * s.render.height;
    const uint64_t layers = 1 + s.render.aovs.size();
    uint64_t bytes = pixels * layers * sizeof(Vec3f) * 3; // accumulate, output, EXR copy
    // More than one pass: the pass sums in double, with squares for the image and the caustic
    // layer's error estimate (engine/progressive/pass_accumulator.h), and the mean.
    if (s.render.passes > 1 || s.render.timeLimit > 0 || s.render.targetError > 0)
        bytes += pixels *
                 (layers * 3 * sizeof(double) + 2 * 3 * sizeof(double) + layers * sizeof(Vec3f));
    // Adaptive passes (engine/progressive/adaptive_sampler.h): per pixel the sampler's count and
    // moments, the plan with its squares, the weighted sums' cross terms and counts, the
    // "samples" layer.
    if (s.render.wantsAdaptive() && s.render.passes > 1)
        bytes += pixels * (sizeof(uint64_t) + 2 * sizeof(Vec3d) + sizeof(uint32_t) + sizeof(Vec3d) +
                           2 * 3 * sizeof(double) + 2 * sizeof(double) + sizeof(uint32_t) +
                           2 * sizeof(Vec3f));
    uint64_t triangles = 0;
    for (auto& o : s.objects)
        if (o.mesh) triangles += o.mesh->triangleCount();
    bytes += triangles * kBytesPerTriangle;
    // The first environment's map: its texels and distribution (the studios' fixed size, an
    // image's size as the parser read it), twice while it is built.
    for (const LightDesc& l : s.lights)
        if (l.type == LightType::Environment) {
            if (l.studio != StudioPreset::None)
                bytes += 2 * EnvironmentMap::bytesFor(kStudioWidth, kStudioHeight);
            else if (!l.file.empty())
                bytes += 2 * EnvironmentMap::bytesFor(l.mapWidth, l.mapHeight);
            break;
        }
    if (s.render.integrator != IntegratorKind::Pt) {
        const uint64_t photons = s.render.photons.caustic + s.render.photons.global;
        bytes += photons * sizeof(Photon) * 2; // traced, then reordered into the kd-tree
        if (s.render.integrator == IntegratorKind::Gpm)
            bytes += s.render.photons.caustic * kGroupingBytesPerCausticPhoton;
    }
    return bytes + kProcessBytes;
}

} // namespace gpm
