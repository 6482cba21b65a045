// Loading triangle meshes from OBJ/PLY/OFF/STL files (OpenMesh), with a topology report.
#pragma once

#include "scenedesc/scene_desc.h"

#include <string>
#include <vector>

namespace gpm {

struct MeshLoadResult {
    MeshData mesh;                     // in the file's coordinates; facet = triangle
    std::vector<std::string> errors;   // the mesh is unusable when not empty
    std::vector<std::string> warnings; // open / non-manifold edges, degenerate faces, inward
    size_t openEdges = 0, nonManifoldEdges = 0, degenerateFaces = 0;
    double signedVolume = 0;  // about the vertices' centroid; < 0: wound inward
    bool windsInward = false; // below -1e-6 · (bounding-box diagonal)³, so flat sheets don't count
    bool ok() const { return errors.empty(); }
};

// Reads the file; polygons are fan-triangulated. Degenerate (zero-area) triangles are dropped and
// counted; edges are counted on positions welded exactly, so duplicated vertices do not hide
// open or non-manifold edges. A negative signed volume (inward winding) is a warning; the faces are
// kept as the file has them.
MeshLoadResult loadMeshFile(const std::string& path);

} // namespace gpm
