// Grouped photon mapping (dissertation ch. 4): pm's photon and render passes with the caustic map
// (and the global map if grouping.maps has "global") replaced by grouped photon maps.
#pragma once

#include "engine/grouping/grouped_map.h"
#include "engine/grouping/merge.h"
#include "engine/integrators/pm/pm_integrator.h"

#include <memory>
#include <string>

namespace gpm {

// Per-facet unit normals of the scene's global facet numbering (area-weighted over a facet's
// triangles; zero for ids without geometry, e.g. area-light quads).
std::vector<Vec3f> facetNormals(const Scene& scene);

// The specular (mirror/dielectric) objects' meshes with global facet ids, for merging.
std::vector<MergeMesh> specularMeshes(const Scene& scene);

// What turning one photon map into a grouped map produced (also written into the stats).
struct GroupingReport {
    MergeResult merge;
    double buildSeconds = 0;
    double noiseFluxShare = 0;    // noise-group photons' share of the map's flux
    double droppedFluxShare = 0;  // of which not absorbed by a valid group (really dropped)
    uint64_t absorbedPhotons = 0; // noise photons the fallback put into valid groups
    uint64_t photons = 0;
};

// Histories with the receiver turned into (facet, side): the last entry becomes 2·facet + side,
// side = 1 when the photon arrived on the back of the facet's winding normal (docs/gpm.md).
HistorySet receiverSidedHistories(const PhotonMapData& map, const std::vector<Vec3f>& facetN,
                                  std::vector<Vec3f>& orientedNormals);

// Cluster, merge and build `out` from one photon map. `nearest`: the estimate's N (groups of at
// most N photons stay out of the shared search tree; 0 keeps every group in it).
// beams: a progressive render's memory of earlier passes (the merge, each beam's outline), used
// and updated; null for a render that carries nothing.
GroupingReport buildGroupedMap(const PhotonMapData& map, const Scene& scene,
                               const GroupingSettings& gs, const RenderControl& control,
                               GroupedPhotonMap& out, uint32_t nearest = 0,
                               BeamMemory* beams = nullptr);
void reportGrouping(const GroupingReport& r, const GroupedPhotonMap& map, const std::string& prefix,
                    RenderStats& stats);

class GpmIntegrator : public PhotonMapIntegrator {
public:
    RenderResult render(const Scene& scene, const SceneDesc& desc, const PassInfo& pass,
                        const RenderControl& control) override;

protected:
    const char* name() const override { return "gpm"; }
    bool wantsHistories(const SceneDesc& desc) const override;
    void buildLookups(PhotonPassResult& pass, const Scene& scene, const SceneDesc& desc,
                      const RenderControl& control, RenderStats& stats) override;
    bool supportsAov(Aov a) const override;
    Vec3f extraAov(Aov a, const Hit& hit, const Vec3f& n,
                   QueryContext* causticContext) const override;

private:
    GroupedPhotonMap m_causticGroups, m_globalGroups;
    // Carried from pass to pass of one render (grouping.carry_beams), cleared at pass 0.
    BeamMemory m_causticBeams, m_globalBeams;
};

std::unique_ptr<Integrator> makeGpmIntegrator();

} // namespace gpm
