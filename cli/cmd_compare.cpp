// `gpm compare IMAGE.exr... --reference REF.exr [--scene SCENE.yaml]`: each image's error against
// a reference, its brightness (luminance) and colour (chroma) parts, over the whole image and,
// given the scene, over its stones, the caustic on the floor and the plain floor; with each
// channel's mean against the reference's (a colour shift shows there, noise does not).
#include "cli/commands.h"
#include "engine/output/output.h"
#include "experiments/caustic_region.h"
#include "experiments/image_metrics.h"
#include "sceneformat/parser.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gpm::cli {
namespace {

struct CompareArgs {
    std::vector<std::string> images;
    std::string reference, scene;
};

// The regions a gem scene is judged on: stones (the camera's view of their triangles), the
// floor's caustic (the reference's caustic region without the stones grown by 3 px), and the
// plain floor (neither, grown apart by 3 px more).
std::vector<std::pair<std::string, std::optional<Mask>>> regions(const Image& ref,
                                                                 const SceneDesc* scene) {
    std::vector<std::pair<std::string, std::optional<Mask>>> out;
    out.emplace_back("image", std::nullopt);
    if (!scene) return out;
    Mask stones = gemMask(*scene, ref.width, ref.height, 0);
    Mask near = gemMask(*scene, ref.width, ref.height, 6);
    std::optional<Mask> caustic = floorCausticRegion(ref, *scene);
    Mask plain = near;
    for (size_t i = 0; i < plain.inside.size(); ++i)
        plain.inside[i] = !near.inside[i] && !(caustic && caustic->inside[i]);
    out.emplace_back("stones", stones);
    if (caustic) out.emplace_back("caustic", *caustic);
    out.emplace_back("plain floor", plain);
    return out;
}

int compare(const CompareArgs& a) {
    Image ref = readExr(a.reference);
    std::optional<SceneDesc> scene;
    if (!a.scene.empty()) {
        SceneParseResult r = parseSceneFile(a.scene);
        if (!r.ok()) {
            for (auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
            return 2;
        }
        scene = *r.scene;
    }
    auto regs = regions(ref, scene ? &*scene : nullptr);
    std::printf("| image | region | pixels | RMSE | luminance | chroma | chroma share | mean R/G/B "
                "vs reference |\n|---|---|---|---|---|---|---|---|\n");
    for (const std::string& path : a.images) {
        Image im = readExr(path);
        if (im.width != ref.width || im.height != ref.height)
            throw std::runtime_error(path + " is " + std::to_string(im.width) + "x" +
                                     std::to_string(im.height) + ", the reference " +
                                     std::to_string(ref.width) + "x" + std::to_string(ref.height));
        for (auto& [name, mask] : regs) {
            const Mask* m = mask ? &*mask : nullptr;
            ColourError e = colourError(im, ref, m);
            size_t pixels = m ? m->count() : ref.pixels.size();
            double share = e.rgb > 0 ? e.chroma * e.chroma / (e.rgb * e.rgb) : 0;
            std::printf("| %s | %s | %zu | %.4f | %.4f | %.4f | %.0f%% | %.4f / %.4f / %.4f |\n",
                        path.c_str(), name.c_str(), pixels, e.rgb, e.luminance, e.chroma,
                        100 * share, e.meanRatio.x, e.meanRatio.y, e.meanRatio.z);
        }
    }
    return 0;
}

} // namespace

void addCompareCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand(
        "compare", "Error of EXR images against a reference: RMSE split into luminance and chroma, "
                   "by region of a gem scene");
    cmd->add_option("images", args->images, "EXR images to judge")->required();
    cmd->add_option("--reference", args->reference,
                    "the reference EXR (with a caustic layer for "
                    "the caustic region)")
        ->required();
    cmd->add_option("--scene", args->scene,
                    "the scene the images show: adds its stones, floor caustic and plain floor");
    cmd->callback([args, &exitCode] {
        try {
            exitCode = compare(*args);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "gpm compare: %s\n", e.what());
            exitCode = 1;
        }
    });
}

} // namespace gpm::cli
