// `gpm gem --cut pear --ratio 1.6 [--diameter 1] [--table ...] ... [-o pear.ply]`: generates a
// stone, prints its metrics and writes it as PLY, OBJ, OFF or STL (by extension) via OpenMesh.
// `gpm gem --design FILE.asc [--diameter D] [-o mesh.ply]` does the same for a GemCad design.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "cli/commands.h"
#include "core/files.h"
#include "sceneformat/gems/gem.h"
#include "sceneformat/gems/gemcad.h"

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace gpm::cli {
namespace {

struct GemArgs {
    std::string cut = "brilliant";
    std::optional<float> ratio, diameter, table, crownAngle, pavilionAngle, girdle, star, lowerHalf,
        culet, corner;
    std::string output;
    std::string design; // a GemCad .asc file instead of a generated cut
};

bool writeMesh(const MeshData& mesh, const std::string& path) {
    using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;
    OmMesh om;
    std::vector<OmMesh::VertexHandle> vh;
    vh.reserve(mesh.positions.size());
    for (const Vec3f& p : mesh.positions) vh.push_back(om.add_vertex(OmMesh::Point(p.x, p.y, p.z)));
    for (const auto& t : mesh.triangles)
        if (!om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]).is_valid()) return false;
    omlog().disable(); // the writers announce themselves on the log stream
    return OpenMesh::IO::write_mesh(om, path);
}

// The lines both kinds of stone end with, and the mesh file when asked for.
int finishStone(const MeshData& mesh, double pavilionDepth, double totalDepth, double volume,
                const std::string& output) {
    std::printf("pavilion depth  %.2f %%\n", 100 * pavilionDepth);
    std::printf("total depth     %.2f %%\n", 100 * totalDepth);
    std::printf("volume          %.6g (scene units^3)\n", volume);
    if (!output.empty()) {
        if (!writeMesh(mesh, output)) {
            std::fprintf(stderr, "gpm gem: error: could not write %s\n", output.c_str());
            return 1;
        }
        std::printf("wrote %s\n", output.c_str());
    }
    return 0;
}

int runDesign(const GemArgs& a) {
    std::string text;
    if (!readFile(a.design, text)) {
        std::fprintf(stderr, "gpm gem: error: cannot read %s\n", a.design.c_str());
        return 1;
    }
    DesignParseResult r = parseGemCad(text);
    MeshData mesh;
    if (r.ok()) r.errors = buildDesign(*r.design, a.diameter.value_or(0.0f), mesh);
    if (!r.errors.empty()) {
        for (const DesignError& e : r.errors)
            std::fprintf(stderr, "%s\n", e.format(a.design).c_str());
        return 2;
    }
    const GemCadDesign& d = *r.design;
    DesignMetrics m = measureDesign(d, mesh);
    std::printf("%s: %u facets, %zu triangles, %zu vertices\n", a.design.c_str(), mesh.facetCount,
                mesh.triangleCount(), mesh.positions.size());
    for (const std::string& h : d.header) std::printf("  %s\n", h.c_str());
    std::printf("gear %d, symmetry %d%s", d.gear, d.symmetry, d.mirror ? " mirrored" : "");
    if (d.ior) std::printf(", index %g", *d.ior);
    std::printf("\nfacets by tier:");
    for (auto& [tier, n] : m.facetsByTier) std::printf(" %s %d", tier.c_str(), n);
    std::printf("\nwidth           %.6g, length/width %.4g\n", m.width, m.length / m.width);
    std::printf("crown height    %.2f %% of the width\n", 100 * m.crownHeight);
    return finishStone(mesh, m.pavilionDepth, m.totalDepth, m.volume, a.output);
}

int runGem(const GemArgs& a) {
    if (!a.design.empty()) return runDesign(a);
    GemDesc gem;
    for (GemCut c : kAllCuts)
        if (a.cut == toString(c)) gem.cut = c;
    gem.ratio = a.ratio.value_or(defaultRatio(gem.cut));
    gem.diameter = a.diameter.value_or(1.0f);
    GemProportions& p = gem.proportions;
    p = defaultProportions(gem.cut);
    p.table = a.table.value_or(p.table);
    p.crownAngle = a.crownAngle.value_or(p.crownAngle);
    p.pavilionAngle = a.pavilionAngle.value_or(p.pavilionAngle);
    p.girdle = a.girdle.value_or(p.girdle);
    p.star = a.star.value_or(p.star);
    p.lowerHalf = a.lowerHalf.value_or(p.lowerHalf);
    p.culet = a.culet.value_or(p.culet);
    p.corner = a.corner.value_or(p.corner);

    auto problems = checkGem(gem);
    if (!problems.empty()) {
        for (const std::string& m : problems)
            std::fprintf(stderr, "gpm gem: error: %s\n", m.c_str());
        return 2;
    }
    MeshData mesh = generateGem(gem);
    GemMetrics m = measureGem(gem, mesh);
    std::printf("%s, width %g", toString(gem.cut), gem.diameter);
    if (gem.cut != GemCut::Brilliant) std::printf(", length/width %g", gem.ratio);
    std::printf(": %u facets, %zu triangles, %zu vertices\n", mesh.facetCount, mesh.triangleCount(),
                mesh.positions.size());
    std::printf("facets by kind:");
    for (auto& [kind, n] : m.facetsByKind) std::printf(" %s %d", kind.c_str(), n);
    std::printf("\ncrown height    %.2f %% of the width\n", 100 * m.crownHeight);
    std::printf("girdle          %.2f %%\n", 100.0 * p.girdle);
    return finishStone(mesh, m.pavilionDepth, m.totalDepth, m.volume, a.output);
}

} // namespace

void addGemCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<GemArgs>();
    CLI::App* cmd = app.add_subcommand(
        "gem", "Generate a gem cut: print its metrics, write it as PLY/OBJ/OFF/STL (docs/gems.md)");
    std::vector<std::string> cutNames;
    for (GemCut c : kAllCuts) cutNames.push_back(toString(c));
    cmd->add_option("--cut", args->cut,
                    "brilliant | emerald | pear | oval | marquise | cushion | princess | heart")
        ->check(CLI::IsMember(cutNames))
        ->capture_default_str();
    cmd->add_option("--ratio", args->ratio,
                    "length / width (emerald 1.35-1.65, pear 1.45-1.75, oval 1.3-1.5, marquise "
                    "1.75-2.25, cushion 1-1.2, princess 1-1.05, heart 0.9-1.1)");
    cmd->add_option("--design", args->design,
                    "a GemCad design (.asc) instead of --cut: its facets, metrics and mesh");
    cmd->add_option("--diameter", args->diameter,
                    "girdle width in scene units (default 1; a design keeps its own units)");
    cmd->add_option("--table", args->table, "table width / width (0.45-0.70)");
    cmd->add_option("--crown-angle", args->crownAngle, "degrees (25-40)");
    cmd->add_option("--pavilion-angle", args->pavilionAngle, "degrees (37-45)");
    cmd->add_option("--girdle", args->girdle, "girdle thickness / width (0.005-0.06)");
    cmd->add_option("--star", args->star, "star length, share of the crown (0.3-0.7)");
    cmd->add_option("--lower-half", args->lowerHalf, "lower half length, share (0.6-0.9)");
    cmd->add_option("--culet", args->culet, "culet width / width (0-0.05)");
    cmd->add_option("--corner", args->corner, "emerald cut-corner leg / width (0.05-0.25)");
    cmd->add_option("-o,--output", args->output, "mesh file to write (.ply, .obj, .off, .stl)");
    cmd->callback([args, &exitCode] { exitCode = runGem(*args); });
}

} // namespace gpm::cli
