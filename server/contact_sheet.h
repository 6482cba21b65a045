// A catalog's contact sheet on the server: the captions `gpm catalog` puts under each preview (the
// item's name and the values its matrix set), composed by experiments/contact_sheet.h.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace gpm::server {

// "name; key=value; ..." for a catalog item: the name, then the overrides the matrix applied
// that the name does not already spell.
std::string catalogItemCaption(const std::string& name,
                               const std::vector<std::pair<std::string, std::string>>& overrides);

// Writes a captioned PNG grid of `previews` to `outPath` (the CLI's sheet and tile size): item i
// captioned with captions[names[i]] from `captions` (an object written at submission), or with
// its name when that has none. Missing previews become empty cells. Returns false and sets `error`
// on failure.
bool writeCatalogContactSheet(const std::vector<std::string>& previews,
                              const std::vector<std::string>& names, const nlohmann::json& captions,
                              const std::string& outPath, std::string& error);

} // namespace gpm::server
