// Every example scene in scenes/ renders: parsed as a user's `gpm render` would, then shrunk
// (image, samples, photons) so the whole set takes seconds, it must produce a lit image with no
// NaN or Inf and report which light lit it. Catches an example that validates but cannot render
// (a map that will not load, a stone the engine rejects).
#include "engine/render.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace gpm;

TEST(ExampleScenes, EveryOneRendersALitImageSmall) {
    std::vector<std::filesystem::path> files;
    for (auto& e : std::filesystem::directory_iterator(std::string(GPM_SOURCE_DIR) + "/scenes"))
        if (e.path().extension() == ".yaml") files.push_back(e.path());
    ASSERT_GE(files.size(), 15u);
    for (const auto& f : files) {
        SceneParseResult r = parseSceneFile(f.string());
        ASSERT_TRUE(r.ok()) << f;
        SceneDesc s = *r.scene;
        s.render.width = 40;
        s.render.height = 30;
        s.render.spp = 1;
        s.render.passes = 1;
        s.render.timeLimit = 0;
        s.render.targetError = 0;
        s.render.threads = 2;
        s.render.photons.caustic = std::min<uint64_t>(s.render.photons.caustic, 3000);
        s.render.photons.global = std::min<uint64_t>(s.render.photons.global, 1000);
        RenderResult out = render(s);
        double sum = 0;
        for (const Vec3f& p : out.image.pixels) sum += p.x + p.y + p.z;
        EXPECT_GT(sum, 0) << f.filename() << " rendered black";
        EXPECT_EQ(out.stats.number("image", "nan_inf_pixels"), 0) << f.filename();
        bool mapped = false;
        for (const LightDesc& l : s.lights)
            mapped |= l.type == LightType::Environment &&
                      (l.studio != StudioPreset::None || !l.file.empty());
        if (mapped) {
            EXPECT_NE(out.stats.find("scene", "environment_map_size"), nullptr) << f.filename();
        }
    }
}
