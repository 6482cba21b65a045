// Named refractive-index presets (Sellmeier / Cauchy fits from the literature), shared by the
// parser and the engine.
#pragma once

#include "scenedesc/scene_desc.h"

#include <optional>
#include <string>
#include <vector>

namespace gpm {

// The preset's dispersion formula, with IorDesc::preset set to `name`; nullopt if unknown.
std::optional<IorDesc> iorPreset(const std::string& name);
// All preset names, in documentation order.
std::vector<std::string> iorPresetNames();
// Where the preset's coefficients come from (for docs and `gpm validate --print` comments).
std::string iorPresetSource(const std::string& name);

} // namespace gpm
