// The traceable scene: one Embree 3 triangle geometry per object (and per area light quad), the
// engine's materials and lights, global facet ids. Embree stays behind a pimpl.
#pragma once

#include "core/ray.h"
#include "engine/camera/camera.h"
#include "engine/lights/light.h"
#include "engine/materials/material.h"
#include "engine/scene/escape_test.h"
#include "engine/spectral/spectrum.h"
#include "scenedesc/scene_desc.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace gpm {

struct ConvexSolid;

// Per object: its mesh, its material and where its facet ids start in the global numbering.
struct SceneObject {
    const ObjectDesc* desc = nullptr; // points into the SceneDesc the Scene was built from
    std::shared_ptr<const MeshData> mesh;
    uint32_t materialIndex = 0;
    uint32_t facetOffset = 0; // global facet = facetOffset + mesh->facetIds[prim]
    uint32_t facetCount = 0;
};

class Scene {
public:
    // Builds Embree geometry from world-space meshes. `desc` must outlive the Scene.
    // Throws std::runtime_error on Embree failure or invalid input (bad material index, ...).
    Scene(const SceneDesc& desc, const SpectralContext& spectral);
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Closest hit in [ray.tmin, ray.tmax]. Fills every Hit field. Counts one ray.
    bool intersect(const Ray& ray, Hit& hit) const;
    // Any hit in [ray.tmin, tmax] (ray.tmax is ignored). Counts one ray.
    bool occluded(const Ray& ray, float tmax) const;

    const SceneDesc& desc() const { return m_desc; }
    const std::vector<SceneObject>& objects() const { return m_objects; }
    const std::vector<Material>& materials() const { return m_materials; }
    const Material& objectMaterial(uint32_t object) const {
        return m_materials[m_objects[object].materialIndex];
    }
    const std::vector<Light>& lights() const { return m_lights; }
    const LightSampler& lightSampler() const { return m_lightSampler; }
    // The environment light, or nullptr.
    const Light* environment() const {
        return m_environment >= 0 ? &m_lights[m_environment] : nullptr;
    }
    int environmentIndex() const { return m_environment; }
    const Camera& camera() const { return m_camera; }
    const SpectralContext& spectral() const { return m_spectral; }
    // Bounds of all objects and area lights.
    const Bounds3f& bounds() const { return m_bounds; }
    Vec3f boundingCenter() const { return m_bounds.center(); }
    float boundingRadius() const;

    // Total facets (objects, then area light quads) = the size of the global facet numbering.
    uint32_t facetCount() const { return m_facetCount; }
    // Object owning a global facet id (kInvalidId for area light quads / out of range).
    uint32_t facetObject(uint32_t facet) const;
    size_t triangleCount() const { return m_triangleCount; }

    // True when some object has a mirror or dielectric material.
    bool hasSpecular() const;
    // True when some point or spot light exists.
    bool hasDeltaLight() const;

    // Rays traced through intersect/occluded since construction (or the last reset), summed
    // over threads. Cheap per-thread counters.
    uint64_t rayCount() const;
    // Of those, rays intersect() cast again with a tilted direction because the first looked
    // like a slip through a vertex (not in rayCount): a miss from inside a closed mesh (its
    // facet planes decide for a convex one, its box otherwise) or a back face hit from outside.
    uint64_t retryCount() const;
    // Of rayCount, rays intersect() answered from a convex solid's facet planes instead of
    // Embree: rays from inside a solid no other geometry enters (engine/scene/plane_exit.h).
    uint64_t planeExitCount() const;
    // Object i's mesh as a convex solid (its facet planes), or null: not closed, not convex, or
    // too many triangles to test (engine/scene/convex_solid.h).
    const ConvexSolid* convexSolid(size_t objectIndex) const;
    // Object i's box, and whether all its vertices lie on one plane (a floor, a quad, a flat
    // mesh: a ray spawned off it never meets it again).
    const Bounds3f& objectBounds(size_t objectIndex) const;
    bool isPlanar(size_t objectIndex) const;
    void resetRayCount();
    double buildSeconds() const { return m_buildSeconds; }

    // Rays that need not be cast because they would miss (engine/scene/escape_test.h): for
    // photons, to which area light quads are black, and for radiance, which must see them.
    const EscapeTest& photonEscape() const { return m_photonEscape; }
    const EscapeTest& radianceEscape() const { return m_radianceEscape; }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    const SceneDesc& m_desc;
    SpectralContext m_spectral;
    std::vector<SceneObject> m_objects;
    std::vector<Material> m_materials; // desc materials, then one black matte for light quads
    std::vector<Light> m_lights;
    LightSampler m_lightSampler;
    int m_environment = -1;
    Camera m_camera;
    Bounds3f m_bounds;
    uint32_t m_facetCount = 0;
    size_t m_triangleCount = 0;
    double m_buildSeconds = 0;
    EscapeTest m_photonEscape, m_radianceEscape;
};

} // namespace gpm
