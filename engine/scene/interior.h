// What a path segment that ran inside a dielectric costs it, shared by camera paths and photon
// paths.
#pragma once

#include "engine/materials/material.h"
#include "engine/scene/scene.h"

namespace gpm {

// Applies Beer-Lambert absorption for the segment that ended at `hit` when it ran inside an
// absorbing dielectric (the hit is on the back face of a dielectric).
inline void applyInteriorAbsorption(const Hit& hit, const SampledWavelengths& wl,
                                    SampledSpectrum& beta) {
    if (!hit.frontFace && hit.material->type() == MaterialType::Dielectric &&
        hit.material->hasAbsorption())
        beta *= hit.material->transmittance(hit.t, wl);
}

} // namespace gpm
