// Internal to sceneformat: what a mesh file must pass before OpenMesh reads it (mesh_load.cpp).
// OpenMesh's readers trust the counts and names in a file; these checks walk each format as its
// reader would and refuse what would make it allocate, spin or open other files.
#pragma once

#include <string>
#include <vector>

namespace gpm::detail {

// PLY read by its specification (ascii or binary, every count checked against the data) into a
// canonical binary little-endian copy (float x y z, int face lists) for OpenMesh; false + `why`.
bool plyToCanonical(const std::string& path, std::string& canonical, std::string& why);
// OFF header counts against the data they claim; false + `why` when the data cannot hold them.
bool offCountsOk(const std::string& path, std::string& why);
// Blanks `mtllib` lines (the scene gives materials; OpenMesh would open the named files).
void blankMaterialLibraries(std::string& data);
// Faces with repeated vertices and coordinates OpenMesh would drop, with line numbers.
void scanObj(const std::string& text, std::vector<std::string>& errors);

} // namespace gpm::detail
