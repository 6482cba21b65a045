// A captioned contact sheet for batch commands: previews in a grid, each with its caption in a
// strip below the image (server/contact_sheet.cpp overlays labels; reports need them readable).
#pragma once

#include <string>
#include <vector>

namespace gpm {

// A TrueType font for captions and plot labels (DejaVu Sans from fonts-dejavu-core), or "" when
// none is installed (then text is left out, the images are still complete).
std::string reportFontPath();

// Writes a PNG grid: `tile` px cells, `captions[i]` under preview i (wrapped to two lines). Missing
// previews become empty cells. Throws std::runtime_error when the sheet cannot be written.
void writeCaptionedContactSheet(const std::vector<std::string>& previews,
                                const std::vector<std::string>& captions,
                                const std::string& outPath, int tile = 256);

} // namespace gpm
