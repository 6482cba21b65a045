// The procedural studios (`{type: studio, preset: ...}`): environment maps generated around the
// camera's view, so a scene needs no image file. Geometry and radiance: docs/lights.md.
#pragma once

#include "engine/lights/environment_map.h"
#include "scenedesc/scene_desc.h"

#include <memory>

namespace gpm {

// Map resolution of the studios: 0.35° per texel, fine enough for the spots' 2.5° discs.
constexpr int kStudioWidth = 1024, kStudioHeight = 512;

// viewDir: unit direction from the scene towards the viewer (camera.from − camera.to); the
// lightbox's opening and the dome's head shadow face it, the spots are placed around it.
EnvironmentMap makeStudio(StudioPreset preset, const Vec3f& viewDir);

// The map of an environment light: its image (rotated into the world), its studio, or nullptr
// for the constant environment. Throws std::runtime_error when the image cannot be read.
std::shared_ptr<const EnvironmentMap> environmentMapFor(const LightDesc& light,
                                                        const Vec3f& viewDir);

} // namespace gpm
