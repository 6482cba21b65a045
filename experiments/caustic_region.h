// The caustic region of a render with a caustic layer, shared by `gpm study` and `gpm reproduce`
// so both measure over the same pixels; and the floor part of it on a gem scene (reproduce's
// brilliant finding and the edge-sharpness test measure the same pixels).
#pragma once

#include "experiments/image_metrics.h"
#include "scenedesc/scene_desc.h"

#include <optional>

namespace gpm {

// Caustic region: pixels whose caustic layer exceeds 5% of its 99.9th percentile. Not the 99th:
// the sphere's focus covers under 1% of the image, so the 99th percentile lies on the walls' level
// (light the sphere reflects everywhere) and the region was 99% of the image. `largestPart` keeps
// only the 8-connected part of greatest flux (the sphere's focus, not the highlight on its top).
// Nothing without a caustic layer or when its 99.9th percentile is not positive.
std::optional<Mask> causticRegion(const Image& im, bool largestPart);

// Pinhole projection of a world point to pixel coordinates (the engine's camera: vertical fov).
Vec2f projectToPixel(const CameraDesc& c, int w, int h, Vec3f p);

// Pixels covered by the scene's gems as the camera sees them (their triangles projected and
// filled), grown by `grow` px.
Mask gemMask(const SceneDesc& s, int w, int h, int grow);

// The caustic region (causticRegion of `reference`, all parts) without the scene's gems grown by
// `grow` px: a gem's caustic layer also holds the stone's own facets, whose sharp geometric edges
// are the same for every integrator and would swamp the floor's. Nothing without a caustic layer.
std::optional<Mask> floorCausticRegion(const Image& reference, const SceneDesc& s, int grow = 3);

} // namespace gpm
