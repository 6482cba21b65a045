// A captioned contact sheet for batch commands: previews in a grid, each with its caption in a
// strip below the image, never over it, wrapped between words.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace gpm {

// A TrueType font for captions and plot labels (DejaVu Sans from fonts-dejavu-core), or "" when
// none is installed (then text is left out, the images are still complete).
std::string reportFontPath();

// Splits `text` into lines at most `maxWidth` wide (as `width` measures them), breaking at spaces
// and after - _ ; , / = (and a '.' before a letter), never inside a word. Only a word wider than
// a line by itself is shortened with "…"; so is the last line when more than `maxLines` are needed.
std::vector<std::string> wrapCaption(const std::string& text, int maxWidth, size_t maxLines,
                                     const std::function<int(const std::string&)>& width);

// Writes a PNG grid: `tile` px cells, `captions[i]` in a strip under preview i (wrapped to the
// tile's width; the strip holds two lines, more, up to four, when a caption needs them). Missing
// previews become empty cells. Throws std::runtime_error when the sheet cannot be written.
void writeCaptionedContactSheet(const std::vector<std::string>& previews,
                                const std::vector<std::string>& captions,
                                const std::string& outPath, int tile = 256);

} // namespace gpm
