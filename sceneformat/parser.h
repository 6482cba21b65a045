// Scene and catalog files to validated SceneDescs, with every error located (file:line:column).
#pragma once

#include "scenedesc/printer.h"
#include "scenedesc/scene_desc.h"

#include <optional>
#include <string>
#include <vector>

namespace gpm {

struct SceneError {
    std::string file;     // as given (or the virtual name for in-memory text)
    int line = 0;         // 1-based; 0 = unknown
    int column = 0;       // 1-based; 0 = unknown
    std::string path;     // key path: "objects[2].material"
    std::string message;  // "unknown material \"diamnd\" (did you mean \"diamond\"?)"
    bool warning = false; // warnings (mesh problems, ...) do not make the scene invalid
    // "file:line:column: path: message"
    std::string format() const;
};

struct ParseOptions {
    // Extra folders scene files may reference outside their own (CLI --allow-paths).
    std::vector<std::string> allowedPaths;
    // Load mesh files and generate meshes (false: check keys only, e.g. for a quick lint).
    bool buildMeshes = true;
};

struct SceneParseResult {
    std::optional<SceneDesc> scene; // set when there were no errors
    std::vector<SceneError> errors; // errors and warnings, in file order
    bool ok() const { return scene.has_value(); }
};

// A scene file on disk.
SceneParseResult parseSceneFile(const std::string& path, const ParseOptions& options = {});
// Scene text in memory; relative paths resolve against baseDir (which they may not leave).
SceneParseResult parseSceneText(const std::string& text, const std::string& virtualName,
                                const std::string& baseDir, const ParseOptions& options = {});

struct CatalogItem {
    // The matrix values joined by '-' ("brilliant-diamond", "spp=16"; the catalog's name without a
    // matrix): file-safe, unique in the catalog, the same every time the catalog is read.
    std::string name;
    std::vector<std::pair<std::string, std::string>> overrides; // key path, value as YAML
    std::vector<std::pair<std::string, std::string>> matrix;    // the matrix's share of those
    SceneDesc scene;
};
struct CatalogParseResult {
    std::string name;
    std::string base;               // the base scene's path as the catalog writes it
    std::vector<CatalogItem> items; // all validated; empty when there were errors
    std::vector<SceneError> errors;
    bool ok() const { return errors.empty() || !hasErrors(); }
    bool hasErrors() const {
        for (auto& e : errors)
            if (!e.warning) return true;
        return false;
    }
};

// The part of an item's name one matrix value gives: the value ("brilliant"), or for a number or
// a flag the key's last part with it ("pavilion_angle=40.75"); only - _ . = and alphanumerics.
std::string catalogValueName(const std::string& key, const std::string& value);

// True when the file's top level has a `catalog:` key.
bool isCatalogFile(const std::string& path);
CatalogParseResult parseCatalogFile(const std::string& path, const ParseOptions& options = {});
CatalogParseResult parseCatalogText(const std::string& text, const std::string& virtualName,
                                    const std::string& baseDir, const ParseOptions& options = {});

} // namespace gpm
