// The caustic region of a render with a caustic layer, shared by `gpm study` and `gpm reproduce`
// so both measure over the same pixels.
#pragma once

#include "engine/analysis/image_metrics.h"

#include <optional>

namespace gpm {

// Caustic region: pixels whose caustic layer exceeds 5% of its 99.9th percentile. Not the 99th:
// the sphere's focus covers under 1% of the image, so the 99th percentile lies on the walls' level
// (light the sphere reflects everywhere) and the region was 99% of the image. `largestPart` keeps
// only the 8-connected part of greatest flux (the sphere's focus, not the highlight on its top).
// Nothing without a caustic layer or when its 99.9th percentile is not positive.
std::optional<Mask> causticRegion(const Image& im, bool largestPart);

} // namespace gpm
