// A catalog's contact sheet, the same for `gpm catalog` and the server: every item's preview,
// captioned below with its name and the matrix values that name does not already spell.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gpm {

// "name; key=value; ...": the item's name, then each matrix value whose part of the name
// (catalogValueName) the name does not hold ("brilliant-diamond" alone for the demo's items).
std::string catalogItemCaption(const std::string& name,
                               const std::vector<std::pair<std::string, std::string>>& matrix);

// Writes the captioned PNG grid (256 px tiles) of `previews` to `outPath`; missing previews
// become empty cells. Throws std::runtime_error when it cannot be written.
void writeCatalogContactSheet(const std::vector<std::string>& previews,
                              const std::vector<std::string>& captions, const std::string& outPath);

} // namespace gpm
