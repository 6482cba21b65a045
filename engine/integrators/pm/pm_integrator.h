// Standard photon mapping (Jensen): photon pass into caustic and global maps, then a render pass
// with specular chains, direct light by shadow rays, caustics and soft indirect from the maps.
// Built to be derived from: grouped photon mapping replaces buildLookups() and keeps the rest.
#pragma once

#include "engine/integrators/integrator.h"
#include "engine/photon_map/estimate.h"
#include "engine/photon_map/kd_tree.h"
#include "engine/photon_map/photon_tracer.h"

#include <atomic>
#include <memory>
#include <string>

namespace gpm {

// Which maps a scene calls for, and why (see docs/photon-mapping.md, "map rules").
struct PhotonMapPlan {
    bool caustic = false, global = false;
    std::string causticReason, globalReason;
    bool finalGather = false;
};
PhotonMapPlan planPhotonMaps(const Scene& scene, const SceneDesc& desc);

class PhotonMapIntegrator : public Integrator {
public:
    // preparePass, then renderPass.
    RenderResult render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                        const RenderControl& control) override;
    // The photon pass and the lookups built from it (the maps), with their stats.
    void preparePass(const Scene& scene, const SceneDesc& desc, const RenderControl& control,
                     RenderStats& stats, const PassInfo& pass = {});
    // The render pass over the prepared lookups: may run any number of times (a benchmark times
    // the passes of pm and gpm in alternation, timeRenderPasses in engine/render.h).
    // Only rows [rowBegin, rowEnd) when given (PixelLoopOptions).
    Image renderPass(const Scene& scene, const SceneDesc& desc, const RenderControl& control,
                     RenderStats& stats, int rowBegin = 0, int rowEnd = -1,
                     const PassInfo& pass = {});

protected:
    // ---- hooks for derived integrators (GPM) ----
    virtual const char* name() const { return "pm"; }
    // Record per-photon intersection histories in the photon pass.
    virtual bool wantsHistories(const SceneDesc&) const { return false; }
    // Turns the photon pass into the lookups the render pass reads (m_causticLookup,
    // m_globalLookup; either may stay null). May move photons out of `pass`. Times itself into
    // stats. Default: one kd-tree per map ("kdtree_build_s").
    virtual void buildLookups(PhotonPassResult& pass, const Scene& scene, const SceneDesc& desc,
                              const RenderControl& control, RenderStats& stats);
    // An extra AOV value at the first diffuse hit for layers pm does not produce (GPM: "groups");
    // return false to leave the layer out (pm warns about it). causticContext: the thread's
    // query context for m_causticLookup (null without a caustic map), after its estimate at hit.
    virtual bool supportsAov(Aov a) const;
    virtual Vec3f extraAov(Aov a, const Hit& hit, const Vec3f& n,
                           QueryContext* causticContext) const {
        (void)a, (void)hit, (void)n, (void)causticContext;
        return {0, 0, 0};
    }

    // Builds one kd-tree per non-empty map and points the lookups at them.
    void buildKdTreeLookups(PhotonPassResult& pass, RenderStats& stats);

    PhotonKdTree m_causticTree, m_globalTree;
    KdTreeLookup m_causticKd, m_globalKd;
    const PhotonLookup* m_causticLookup = nullptr;
    const PhotonLookup* m_globalLookup = nullptr;
    PhotonMapPlan m_plan;
    PassInfo m_pass; // the pass preparePass was last called for (buildLookups may read it)
};

std::unique_ptr<Integrator> makePhotonMapIntegrator();

} // namespace gpm
