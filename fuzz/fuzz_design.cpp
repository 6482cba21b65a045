// libFuzzer target: GemCad design text through parseGemCad and, when it parses, buildDesign and
// measureDesign. A design is refused with located errors or becomes a closed stone; never a crash.
#include "sceneformat/gems/gemcad.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    gpm::DesignParseResult r = gpm::parseGemCad(text);
    for (auto& e : r.errors)
        if (e.message.empty() || e.line < 0 || e.column < 0) std::abort();
    if (!r.ok()) return 0;
    gpm::MeshData mesh;
    const auto problems = gpm::buildDesign(*r.design, 1.0, mesh);
    if (problems.empty()) {
        // The builder's promise: a closed mesh whose triangles index its positions.
        if (mesh.triangles.empty() || mesh.facetIds.size() != mesh.triangles.size()) std::abort();
        const size_t n = mesh.positions.size();
        for (auto& t : mesh.triangles)
            if (t[0] >= n || t[1] >= n || t[2] >= n) std::abort();
        (void)gpm::measureDesign(*r.design, mesh);
    } else if (!mesh.triangles.empty()) {
        std::abort(); // refused, yet a mesh
    }
    return 0;
}
