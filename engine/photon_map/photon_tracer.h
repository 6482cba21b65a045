// The photon pass: emission in proportion to light power, parallel tracing with Russian roulette,
// deposits into a caustic map (L S+ D) and a global map, optional intersection histories for GPM.
// Deterministic: photon i draws only from Rng(seed, i, tag), and maps keep emission order.
#pragma once

#include "core/ray.h"
#include "core/stats.h"
#include "engine/photon_map/photon.h"
#include "engine/render_control.h"

#include <cstdint>
#include <vector>

namespace gpm {

class Scene;

// What the global map holds (see docs/photon-mapping.md, "map rules").
enum class GlobalMapContent {
    // Deposits after at least one diffuse bounce (L {S|D}* D {S|D}* D): the map is read directly
    // at the camera's first diffuse hit, where direct light (shadow rays) and caustics (caustic
    // map) are computed separately, so those photons would be counted twice.
    IndirectOnly,
    // Every diffuse deposit (L {S|D}* D), including direct and caustic photons: read only at
    // final-gather hits, whose full outgoing radiance it must give (Jensen's global map).
    All
};

struct PhotonTracerSettings {
    uint64_t causticTarget = 0; // photons to store in the caustic map; 0 = no caustic map
    uint64_t globalTarget = 0;  // photons to store in the global map; 0 = no global map
    GlobalMapContent globalContent = GlobalMapContent::IndirectOnly;
    uint32_t maxDepth = 10; // bounces (surface interactions) per photon path
    uint64_t seed = 1;
    bool recordHistories = false; // fill PhotonMapData::histories (GPM)
    // Aim caustic emission at the specular objects (the default). false: fill the caustic map
    // from the global pass's power-proportional emission (slow; kept to test the targeting).
    bool targetCaustics = true;
    // The global pass stops after globalEmissionFactor · globalTarget emitted photons (at least
    // 1M) even if the map is short: diffuse-diffuse paths are rare in open scenes (reported).
    uint64_t globalEmissionFactor = 25;
    // Safety cap: stop emitting after this many photons even if a map is short (reported).
    uint64_t maxEmitted = 0; // 0 = automatic: max(1000 · largest target, 10M), ≤ 2^32
    // Work cap per pass in traced segments (intersection rays), reported when it stops a pass.
    // Emission counts alone do not bound the work: light trapped by total internal reflection
    // (a light inside a high-IOR stone) makes photons of maxDepth segments each.
    uint64_t maxSegments = 0; // 0 = automatic: max(2^24, 16384 · the pass's targets)
    uint32_t batchSize = 1u << 16;
    // Benchmarks: record the rays of every recordRaysEvery-th photon of each pass (indices 0, k,
    // 2k, ...: the pass's own mix of rays) to replay them as bare Embree rays. 0 = off.
    uint64_t recordRaysEvery = 0;
};

// Why a map's pass stopped emitting.
enum class PhotonStop : uint8_t {
    None,          // no map requested
    Target,        // the map holds its target
    EmissionCap,   // PhotonTracerSettings::maxEmitted (or the global pass's emission factor)
    NothingStored, // no photon reached the map after many emitted (e.g. no caustic path)
    SegmentBudget  // PhotonTracerSettings::maxSegments: photon paths were extremely long
};
const char* toString(PhotonStop s);

// One map as the photon pass produced it, in emission order (photons[i].index == i).
struct PhotonMapData {
    std::vector<Photon> photons;
    PhotonHistories histories; // empty unless recordHistories
    uint64_t emitted = 0;      // photons emitted while this map was being filled
    float powerScale = 0;      // watts = relativePower() · powerScale (= reference / emitted)
    bool complete = false;     // reached its target (false: stopped by the emission cap)
    bool capped = false;       // stopped short by its pass's emission cap or segment budget
    PhotonStop stop = PhotonStop::None;
    uint64_t target = 0;        // photons requested
    uint64_t segments = 0;      // segments traced by the pass that filled it
    uint64_t segmentBudget = 0; // that pass's cap on segments
    size_t bytes() const { return photons.size() * sizeof(Photon) + histories.bytes(); }
};

struct PhotonPassResult {
    PhotonMapData caustic, global;
    uint64_t emitted = 0;         // photons emitted in total
    uint64_t traced = 0;          // of those, traced (the rest carried nothing: aimed at no target)
    uint64_t rays = 0;            // intersection rays traced
    uint64_t escapedSegments = 0; // path segments not cast: they could meet nothing (EscapeTest)
    uint64_t planeExitRays = 0;   // of rays, answered by a solid's facet planes (PlaneExit)
    uint64_t nanPhotons = 0;      // photons dropped for a non-finite power (should stay 0)
    uint64_t spectralPhotons = 0; // traced photons that committed to wavelengths
    double seconds = 0;
    float referencePower = 0;      // sum of the lights' luminance power (W): global storage scale
    float causticReference = 0;    // expected power of one targeted caustic photon (storage scale)
    std::vector<Ray> recordedRays; // PhotonTracerSettings::recordRaysEvery
    std::vector<uint8_t> recordedDepths; // each recorded ray's segment index (0: emission)
};

// Traces photons until each requested map holds its target (at a photon boundary: a map takes
// every deposit of emitted photons 0 .. emitted-1, so it may exceed its target by a few deposits
// of the last photon). Two passes with their own streams: the global map from power-proportional
// emission, Rng(seed, i, "PHOT"); the caustic map from emission aimed at the specular objects'
// bounding spheres (exact: only those photons can make caustic photons), Rng(seed, i, "CAUS").
// Reports progress as phase "photons"; throws RenderCanceled on cancel.
PhotonPassResult tracePhotons(const Scene& scene, const PhotonTracerSettings& settings,
                              const RenderControl& control, double progressBase = 0,
                              double progressSpan = 1);

// Writes the pass's counts into stats section "photons" (and "memory").
void reportPhotonPass(const PhotonPassResult& r, RenderStats& stats);

} // namespace gpm
