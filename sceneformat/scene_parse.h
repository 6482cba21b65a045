// Internal to sceneformat: the stages of turning a YAML tree into a SceneDesc, shared by the
// scene parser, the object parser and the catalog expander.
#pragma once

#include "scenedesc/number_text.h"
#include "sceneformat/yaml_read.h"

namespace gpm::detail {

// Loads YAML text; a syntax error is recorded (with its location) and false returned.
bool loadYaml(const std::string& text, Reader& rd, YAML::Node& out);

// Validates a scene tree and fills `scene` (returns false when there were errors).
bool buildScene(const YAML::Node& root, Reader& rd, const std::string& baseDir,
                const ParseOptions& options, SceneDesc& scene);

// Reports keys of `all` that are not in `allowed` as "does not apply to <what>", others as
// unknown.
void checkTypedKeys(const YAML::Node& n, const std::string& path, Reader& rd,
                    const std::vector<std::string>& allowed, const std::vector<std::string>& all,
                    const std::string& what);
// One entry of lights: [...] (parser_lights.cpp).
void parseLight(const YAML::Node& n, const std::string& path, const std::string& baseDir,
                const ParseOptions& options, Reader& rd, SceneDesc& scene);
// objects: [...] (parser_objects.cpp); materials must already be parsed.
void parseObjects(const YAML::Node& list, Reader& rd, const std::string& baseDir,
                  const ParseOptions& options, SceneDesc& scene);
// An `ior:` value (number, preset name, {cauchy: [...]}, {sellmeier: {b, c}}, or `design`).
bool parseIor(const YAML::Node& n, const std::string& path, Reader& rd, IorDesc& out);
// `ior: design` is kept as this preset until resolveDesignIors fills it in from the GemCad
// design of the gem made of that material (parser_objects.cpp; after parseObjects).
inline constexpr const char* kDesignIor = "design";
void resolveDesignIors(const YAML::Node& root, Reader& rd, SceneDesc& scene);

// Sorts errors into file order (stable for equal locations).
void sortErrors(std::vector<SceneError>& errors);

} // namespace gpm::detail
