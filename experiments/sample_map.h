// The heat map of an adaptive render's per-pixel sample count (its "samples" AOV):
// DIR/NAME.samples.png next to the image and its error plot, so one sees where the samples went.
// Colours run from dark (fewest) to bright yellow (most) on a log scale, with the scale's counts on
// a bar at the right.
#pragma once

#include "core/image.h"

#include <string>

namespace gpm {

// The colour (RGB 0..255) of position t in [0, 1] on the map's scale.
void sampleMapColour(double t, unsigned char rgb[3]);

// Writes the map when the image has a "samples" layer; returns whether it did. Throws
// std::runtime_error when the file cannot be written.
bool writeSampleMap(const Image& image, const std::string& dir, const std::string& name);

} // namespace gpm
