// Test and benchmark helper: a scene's caustic map traced with histories, as gpm traces it.
#pragma once

#include "engine/photon_map/photon_tracer.h"
#include "engine/scene/scene.h"

namespace gpm::testing {

// The photon pass of desc's caustic map only (desc.render.photons.caustic photons, its depth
// and seed), with the intersection histories the grouping reads.
inline PhotonPassResult traceCausticWithHistories(const Scene& scene, const SceneDesc& desc) {
    PhotonTracerSettings st;
    st.causticTarget = desc.render.photons.caustic;
    st.maxDepth = desc.render.maxDepth;
    st.seed = desc.render.seed;
    st.recordHistories = true;
    return tracePhotons(scene, st, RenderControl{});
}

} // namespace gpm::testing
