// The photon pass: batches of photons traced in parallel into per-chunk deposit lists, then
// appended to the maps in emission order so the maps are identical for any thread count.
#include "engine/photon_map/photon_tracer.h"

#include "core/rng.h"
#include "core/sampling.h"
#include "engine/photon_map/targeted_emitter.h"
#include "engine/scene/interior.h"
#include "engine/scene/scene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

namespace gpm {

namespace {

// Stream tag of photon streams: Rng(seed, photon index, kPhotonStream). Camera streams use the
// sample index (< 10^6) in that slot, so the two never share a stream.
constexpr uint64_t kPhotonStream = 0x50484f54u;  // "PHOT": the global pass
constexpr uint64_t kCausticStream = 0x43415553u; // "CAUS": the targeted caustic pass
constexpr uint32_t kChunk = 1024;                // photons per parallel task
constexpr uint64_t kHopeless = 4000000;          // emitted photons after which an empty map stops
// Automatic segment budget of a pass: kSegmentsPerTarget per requested photon (the emission cap,
// 1000 photons per requested one, at 16 segments each), at least kMinSegments. The example scenes
// trace 4-40 segments per requested photon (docs/robustness.md), so only passes whose photons
// are trapped for thousands of bounces reach it.
constexpr uint64_t kSegmentsPerTarget = 16384;
constexpr uint64_t kMinSegments = 1ull << 24;
// Smallest batch once the budget is nearly spent (bounds the overshoot to kMinBatch · maxDepth).
constexpr uint64_t kMinBatch = 64;

// Mean of a throughput factor over the channels in use (RGB: 3; spectral: the live wavelengths).
float meanActive(const SampledSpectrum& s, const SampledWavelengths& wl) {
    if (!wl.spectral) return (s.v[0] + s.v[1] + s.v[2]) * (1.0f / 3.0f);
    float sum = 0;
    int n = 0;
    for (int i = 0; i < kSpectrumSamples; ++i)
        if (wl.pdf[i] > 0) {
            sum += s.v[i];
            ++n;
        }
    return n ? sum / float(n) : 0.0f;
}

enum MapId : uint8_t { kCausticMap = 0, kGlobalMap = 1 };

struct Deposit {
    Photon rec;
    uint64_t emitted;   // emission index of the photon path that made it
    uint32_t histBegin; // into ChunkOut::history
    uint32_t histLen;
    uint8_t map;
};

struct ChunkOut {
    std::vector<Deposit> deposits;
    std::vector<uint32_t> history;
    std::vector<Ray> rays; // PhotonTracerSettings::recordRaysEvery
    std::vector<uint8_t> depths;
    uint64_t traced = 0;
    uint64_t nan = 0;
    uint64_t segments = 0; // path segments, cast or not (the segment budget counts both)
    uint64_t escaped = 0;  // of those, not cast: they could meet nothing (EscapeTest)
    uint64_t spectral = 0; // photons that committed to wavelengths (met a dispersive surface)
};

struct TraceContext {
    const Scene* scene;
    const PhotonTracerSettings* settings;
    const TargetedEmitter* targeted = nullptr; // set: the caustic pass (targeted emission)
    uint64_t stream = kPhotonStream;
    float invReference = 0;
    float wavelengthOffset = 0; // rotation of the pass's golden-ratio wavelength sequence
    bool wantCaustic = false, wantGlobal = false; // maps this pass fills
};

void tracePhoton(const TraceContext& ctx, uint64_t index, ChunkOut& out) {
    const Scene& scene = *ctx.scene;
    const PhotonTracerSettings& st = *ctx.settings;
    Rng rng(st.seed, index, ctx.stream);
    float pmf = 0;
    int li = ctx.targeted ? ctx.targeted->chooseLight(rng.uniform(), pmf)
                          : scene.lightSampler().sample(rng.uniform(), pmf);
    if (li < 0 || !(pmf > 0)) return;
    // RGB until the photon meets a dispersive interface; the hero wavelengths of a pass's
    // photons then follow the golden-ratio sequence by photon index (stratified, and the same
    // on any number of threads).
    SampledWavelengths wl =
        scene.spectral().deferWavelengths(goldenSequence(ctx.wavelengthOffset, index));
    const Light& light = scene.lights()[size_t(li)];
    LightEmissionSample es;
    if (ctx.targeted) {
        if (!ctx.targeted->sample(size_t(li), rng, wl, es)) return;
    } else {
        Vec2f uPos = rng.uniform2();
        Vec2f uDir = rng.uniform2();
        es = light.sampleEmission(uPos, uDir, wl);
        if (!(es.pdf > 0)) return;
    }
    Ray ray = es.ray;
    ++out.traced;
    // The area light's own quad is in the scene: leave its surface.
    if (light.isArea()) ray.o = offsetRayOrigin(ray.o, es.n, ray.d);
    SampledSpectrum beta = es.power * (1.0f / pmf);

    const uint32_t histBegin = uint32_t(out.history.size());
    if (st.recordHistories) out.history.push_back(uint32_t(li));
    bool anyDiffuse = false, anySpecular = false, escapes = false;
    for (uint32_t depth = 0; depth < st.maxDepth; ++depth) {
        Hit hit;
        ++out.segments;
        // It would miss, or meet a light quad: the photon ends either way, as it does below.
        if (escapes) {
            ++out.escaped;
            break;
        }
        if (st.recordRaysEvery > 0 && index % st.recordRaysEvery == 0) {
            out.rays.push_back(ray);
            out.depths.push_back(uint8_t(std::min<uint32_t>(depth, 255)));
        }
        if (!scene.intersect(ray, hit)) break;
        if (hit.light >= 0) break; // light quads are black
        if (st.recordHistories) out.history.push_back(hit.facet);
        applyInteriorAbsorption(hit, wl, beta);
        const Material& m = *hit.material;
        Vec3f wo = -ray.d;
        if (m.isDiffuse()) {
            bool caustic = ctx.wantCaustic && anySpecular && !anyDiffuse;
            bool global =
                ctx.wantGlobal && (anyDiffuse || st.globalContent == GlobalMapContent::All);
            if (caustic || global) {
                Vec3f rgb = scene.spectral().toRgb(beta, wl) * ctx.invReference;
                if (!isFinite(rgb)) {
                    ++out.nan;
                    break;
                }
                Deposit d;
                d.rec = Photon{};
                d.rec.position = hit.p;
                d.rec.setRelativePower(rgb);
                d.rec.direction = encodeOctahedral(wo);
                d.rec.facet = hit.facet;
                d.rec.setDepth(int(depth));
                uint8_t flags = 0;
                if (wl.spectral) flags |= kPhotonSpectral;
                if (wl.secondaryTerminated) flags |= kPhotonDispersed;
                d.emitted = index;
                d.histBegin = histBegin;
                d.histLen = uint32_t(out.history.size()) - histBegin;
                if (caustic) {
                    d.rec.flags = uint8_t(flags | kPhotonCaustic);
                    d.map = kCausticMap;
                    out.deposits.push_back(d);
                }
                if (global) {
                    d.rec.flags = uint8_t(flags | kPhotonGlobal | (caustic ? kPhotonCaustic : 0));
                    d.map = kGlobalMap;
                    out.deposits.push_back(d);
                }
            }
            anyDiffuse = true;
            if (!ctx.wantGlobal) break; // past a diffuse bounce only the global map can gain
        } else {
            anySpecular = true;
        }
        if (m.isDispersive() && scene.spectral().commit(wl, {&beta})) ++out.spectral;
        BsdfSample bs =
            m.sample(wo, hit.ng, wl, rng.uniform(), rng.uniform2(), TransportMode::Importance);
        if (!bs.valid()) break;
        // Russian roulette by the interaction's albedo (dissertation 3.1.2): survivors keep
        // their power (exactly so for grey surfaces), the rest are absorbed.
        float q = std::min(1.0f, meanActive(bs.weight, wl));
        if (!(q > 0) || rng.uniform() >= q) break;
        beta *= bs.weight * (1.0f / q);
        ray = spawnRay(hit, bs.wi);
        escapes = scene.photonEscape().escapes(hit, ray);
    }
}

struct MapBuilder {
    PhotonMapData* data = nullptr;
    uint64_t target = 0;
    bool full = false;
    bool pending = false; // the target was reached by photon pendingIndex's deposits
    uint64_t pendingIndex = 0;
    bool gaveUp = false; // nothing reached this map after kHopeless emitted photons
    bool accepting() const { return target > 0 && !full && !gaveUp; }

    void append(const Deposit& d, const ChunkOut& chunk, bool histories) {
        if (!accepting()) return;
        if (pending && d.emitted != pendingIndex) {
            close();
            return;
        }
        Photon p = d.rec;
        p.index = uint32_t(data->photons.size());
        data->photons.push_back(p);
        if (histories) {
            auto& h = data->histories;
            h.ids.insert(h.ids.end(), chunk.history.begin() + d.histBegin,
                         chunk.history.begin() + d.histBegin + d.histLen);
            h.offsets.push_back(h.ids.size());
        }
        if (!pending && data->photons.size() >= target) {
            pending = true;
            pendingIndex = d.emitted;
        }
    }
    void close() {
        full = true;
        data->complete = true;
        data->emitted = pendingIndex + 1;
    }
};

} // namespace

namespace {

// Emits batches into the given maps (null: not in this pass) until each holds its target, or the
// pass reaches its emission cap or segment budget, or nothing reaches a map. Returns photons
// emitted; adds the segments traced to `segments`.
uint64_t runPass(TraceContext ctx, MapBuilder* caustic, MapBuilder* global, uint64_t cap,
                 uint64_t segmentBudget, const RenderControl& control, PhotonPassResult& result,
                 const std::function<void(double)>& progress) {
    const PhotonTracerSettings& settings = *ctx.settings;
    const uint64_t batch = std::max<uint32_t>(settings.batchSize, kChunk);
    const uint64_t maxPerPhoton = std::max<uint32_t>(settings.maxDepth, 1);
    std::vector<ChunkOut> chunks;
    uint64_t emitted = 0, segments = 0;
    auto accepting = [](MapBuilder* m) { return m && m->accepting(); };
    while ((accepting(caustic) || accepting(global)) && emitted < cap && segments < segmentBudget) {
        if (control.canceled()) throw RenderCanceled();
        ctx.wantCaustic = accepting(caustic);
        ctx.wantGlobal = accepting(global);
        // A photon traces at most maxDepth segments, so a batch that fits the remaining budget
        // at that rate overshoots it by at most kMinBatch photons. Batch sizes depend only on
        // counts, never on timing: the maps stay deterministic.
        uint64_t n = std::min(batch, cap - emitted);
        n = std::min(n, std::max(kMinBatch, (segmentBudget - segments) / maxPerPhoton));
        // Small batches still spread over the threads.
        const uint64_t chunk = std::clamp<uint64_t>(n / 64, 1, kChunk);
        size_t nChunks = size_t((n + chunk - 1) / chunk);
        chunks.resize(nChunks);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, nChunks), [&](const auto& range) {
            for (size_t c = range.begin(); c != range.end(); ++c) {
                ChunkOut& out = chunks[c];
                out.deposits.clear();
                out.history.clear();
                out.rays.clear();
                out.depths.clear();
                out.traced = out.nan = out.segments = out.escaped = out.spectral = 0;
                uint64_t lo = emitted + c * chunk, hi = std::min(emitted + n, lo + chunk);
                for (uint64_t i = lo; i < hi; ++i) tracePhoton(ctx, i, out);
            }
        });
        for (const ChunkOut& out : chunks) {
            result.traced += out.traced;
            result.nanPhotons += out.nan;
            result.spectralPhotons += out.spectral;
            segments += out.segments;
            result.escapedSegments += out.escaped;
            result.recordedRays.insert(result.recordedRays.end(), out.rays.begin(), out.rays.end());
            result.recordedDepths.insert(result.recordedDepths.end(), out.depths.begin(),
                                         out.depths.end());
            for (const Deposit& d : out.deposits)
                (d.map == kCausticMap ? caustic : global)->append(d, out, settings.recordHistories);
        }
        emitted += n;
        double f = 1.0;
        for (MapBuilder* m : {caustic, global}) {
            if (!accepting(m)) continue;
            if (m->pending) m->close();
            // A map nothing reaches (e.g. no light sees a specular object): give up on it.
            else if (m->data->photons.empty() && emitted >= kHopeless)
                m->gaveUp = true;
            f = std::min(f, double(m->data->photons.size()) / double(m->target));
        }
        progress(f);
    }
    for (MapBuilder* m : {caustic, global}) {
        if (!m || m->target == 0) continue;
        PhotonMapData& d = *m->data;
        if (!m->full) d.emitted = emitted; // stopped by the cap or the budget (or gave up)
        d.stop = m->full                     ? PhotonStop::Target
                 : m->gaveUp                 ? PhotonStop::NothingStored
                 : segments >= segmentBudget ? PhotonStop::SegmentBudget
                                             : PhotonStop::EmissionCap;
        d.capped = d.stop == PhotonStop::EmissionCap || d.stop == PhotonStop::SegmentBudget;
        d.target = m->target;
        d.segments = segments;
        d.segmentBudget = segmentBudget;
    }
    return emitted;
}

} // namespace

PhotonPassResult tracePhotons(const Scene& scene, const PhotonTracerSettings& settings,
                              const RenderControl& control, double progressBase,
                              double progressSpan) {
    PhotonPassResult result;
    double t0 = nowSeconds();
    uint64_t rays0 = scene.rayCount(), planeExits0 = scene.planeExitCount();
    for (const Light& l : scene.lights()) result.referencePower += l.power();
    if (scene.lightSampler().empty() || !(result.referencePower > 0) ||
        (settings.causticTarget == 0 && settings.globalTarget == 0))
        return result;

    uint64_t cap = settings.maxEmitted;
    if (cap == 0)
        cap = std::min<uint64_t>(
            std::max<uint64_t>(1000 * std::max(settings.causticTarget, settings.globalTarget),
                               10000000ull),
            0xffffffffull);
    // The budget follows the pass's targets (see kSegmentsPerTarget).
    auto budget = [&](uint64_t targets) {
        if (settings.maxSegments > 0) return settings.maxSegments;
        return std::max(kMinSegments, kSegmentsPerTarget * targets);
    };
    std::vector<TargetSphere> spheres = specularSpheres(scene);
    const double globalShare = settings.globalTarget == 0    ? 0.0
                               : settings.causticTarget == 0 ? 1.0
                                                             : 0.3;
    double lastProgress = 0;
    auto progressFn = [&](double base, double span) {
        return [&, base, span](double f) {
            if (!control.onProgress || nowSeconds() - lastProgress < 0.1) return;
            lastProgress = nowSeconds();
            f = std::min(1.0, base + span * f);
            control.onProgress({"photons", f, progressBase + progressSpan * f});
        };
    };

    // Pass 1, the global map: power-proportional emission (Jensen), every path traced. Without
    // targeting (a test switch) the caustic map is filled here too.
    TraceContext ctx;
    ctx.scene = &scene;
    ctx.settings = &settings;
    ctx.wavelengthOffset = Rng(settings.seed, 0x9b05688c2b3e6c1full).uniform();
    MapBuilder global{&result.global, settings.globalTarget};
    MapBuilder caustic{&result.caustic, spheres.empty() ? 0 : settings.causticTarget};
    result.global.photons.reserve(global.target + 16);
    result.caustic.photons.reserve(caustic.target + 16);
    const bool inPass1 = !settings.targetCaustics;
    if (global.target > 0 || (inPass1 && caustic.target > 0)) {
        ctx.stream = kPhotonStream;
        ctx.invReference = 1.0f / result.referencePower;
        // The global map is soft indirect light: where diffuse-diffuse paths are rare (a stone
        // on an open floor) its pass stops early rather than dominate the photon pass. Stopping
        // at any emission count is unbiased (the scale is 1 / emitted); only noisier.
        uint64_t globalCap = inPass1
                                 ? cap
                                 : std::min(cap, std::max<uint64_t>(settings.globalEmissionFactor *
                                                                        settings.globalTarget,
                                                                    1000000ull));
        result.emitted += runPass(ctx, inPass1 ? &caustic : nullptr, &global, globalCap,
                                  budget(global.target + (inPass1 ? caustic.target : 0)), control,
                                  result, progressFn(0, inPass1 ? 1.0 : globalShare));
        for (PhotonMapData* m : {&result.global, inPass1 ? &result.caustic : nullptr})
            if (m) m->powerScale = m->emitted > 0 ? result.referencePower / float(m->emitted) : 0;
        if (inPass1) result.causticReference = result.referencePower;
    }
    // Pass 2, the caustic map: emission aimed at the specular objects (exact, see
    // TargetedEmitter), so photons that cannot make a caustic are never drawn.
    if (!inPass1 && caustic.target > 0) {
        TargetedEmitter emitter(scene, spheres, settings.seed);
        if (emitter.usable()) {
            ctx.targeted = &emitter;
            ctx.stream = kCausticStream;
            ctx.invReference = 1.0f / emitter.reference();
            result.emitted += runPass(ctx, &caustic, nullptr, cap, budget(caustic.target), control,
                                      result, progressFn(globalShare, 1.0 - globalShare));
            result.caustic.powerScale = result.caustic.emitted > 0
                                            ? emitter.reference() / float(result.caustic.emitted)
                                            : 0;
            result.causticReference = emitter.reference();
        }
    }
    result.rays = scene.rayCount() - rays0;
    result.planeExitRays = scene.planeExitCount() - planeExits0;
    result.seconds = nowSeconds() - t0;
    return result;
}

const char* toString(PhotonStop s) {
    switch (s) {
    case PhotonStop::None:
        return "none";
    case PhotonStop::Target:
        return "target";
    case PhotonStop::EmissionCap:
        return "emission_cap";
    case PhotonStop::NothingStored:
        return "nothing_stored";
    case PhotonStop::SegmentBudget:
        return "segment_budget";
    }
    return "none";
}

void reportPhotonPass(const PhotonPassResult& r, RenderStats& stats) {
    stats.set("photons", "emitted", int64_t(r.emitted), "photons");
    stats.set("photons", "traced", int64_t(r.traced), "photons");
    // Photons that met a dispersive surface and committed to wavelengths; the rest carry RGB.
    if (r.spectralPhotons > 0)
        stats.set("photons", "spectral", int64_t(r.spectralPhotons), "photons");
    stats.set("photons", "photon_rays", int64_t(r.rays), "rays");
    // Segments that could meet nothing a photon can use (leaving the stone away from the floor),
    // so no ray was cast for them; the *_segments counts include them.
    stats.set("photons", "escaped_segments", int64_t(r.escapedSegments), "rays");
    // Of photon_rays, the ones a stone's facet planes answered instead of Embree (PlaneExit).
    stats.set("photons", "plane_exit_rays", int64_t(r.planeExitRays), "rays");
    stats.set("photons", "caustic_emitted", int64_t(r.caustic.emitted), "photons");
    stats.set("photons", "caustic_stored", int64_t(r.caustic.photons.size()), "photons");
    stats.set("photons", "global_emitted", int64_t(r.global.emitted), "photons");
    stats.set("photons", "global_stored", int64_t(r.global.photons.size()), "photons");
    for (auto [name, m] : {std::pair{"caustic", &r.caustic}, std::pair{"global", &r.global}}) {
        if (m->stop == PhotonStop::None) continue;
        std::string key(name);
        stats.set("photons", key + "_segments", int64_t(m->segments), "rays");
        stats.set("photons", key + "_stop", std::string(toString(m->stop)));
        if (m->stop != PhotonStop::SegmentBudget) continue;
        // Say why the map is short: its photons were trapped, not merely unlucky.
        double perPhoton = m->emitted > 0 ? double(m->segments) / double(m->emitted) : 0.0;
        char avg[32];
        std::snprintf(avg, sizeof avg, "%.0f", perPhoton);
        stats.warn(
            key + " photon pass stopped at its budget of " + std::to_string(m->segmentBudget) +
            " traced segments: " + std::to_string(m->emitted) + " photons emitted (" + avg +
            " segments each on average: light trapped, e.g. by total internal reflection), " +
            std::to_string(m->photons.size()) + " of " + std::to_string(m->target) + " stored");
    }
    stats.set("photons", "bytes_per_photon", int64_t(sizeof(Photon)), "B");
    if (r.seconds > 0)
        stats.set("photons", "photons_per_s", double(r.emitted) / r.seconds, "photons/s");
    stats.set("memory", "caustic_map_bytes", int64_t(r.caustic.photons.size() * sizeof(Photon)),
              "B");
    stats.set("memory", "global_map_bytes", int64_t(r.global.photons.size() * sizeof(Photon)), "B");
    size_t hist = r.caustic.histories.bytes() + r.global.histories.bytes();
    if (r.caustic.histories.size() + r.global.histories.size() > 0)
        stats.set("memory", "photon_history_bytes", int64_t(hist), "B");
    if (r.nanPhotons > 0) {
        stats.set("counts", "nan_photons", int64_t(r.nanPhotons), "photons");
        stats.warn(std::to_string(r.nanPhotons) + " photons with a non-finite power were dropped");
    }
}

} // namespace gpm
