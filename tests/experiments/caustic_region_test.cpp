// The caustic region gpm study and gpm reproduce share.
#include "experiments/caustic_region.h"
#include "sceneformat/parser.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace gpm;

TEST(CausticRegion, SmallFocusOnDimBackgroundIsTheFocusOnly) {
    const int w = 64, h = 64;
    Image im(w, h);
    std::vector<Vec3f> caustic(size_t(w) * h, Vec3f(0.01f)); // dim light everywhere
    int focus = 0, highlight = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if ((x - 20) * (x - 20) + (y - 20) * (y - 20) <= 9) // the focus, 29 px (0.7%)
                caustic[size_t(y) * w + x] = Vec3f(10.0f), ++focus;
            else if (std::abs(x - 50) <= 1 && std::abs(y - 50) <= 1) // a smaller highlight
                caustic[size_t(y) * w + x] = Vec3f(10.0f), ++highlight;
        }
    im.aovs["caustic"] = caustic;
    auto all = causticRegion(im, false);
    ASSERT_TRUE(all.has_value());
    EXPECT_EQ(all->count(), size_t(focus + highlight)); // the background stays out
    auto one = causticRegion(im, true);
    ASSERT_TRUE(one.has_value());
    EXPECT_EQ(one->count(), size_t(focus));
    EXPECT_TRUE(one->inside[size_t(20) * w + 20]);
    EXPECT_FALSE(one->inside[size_t(50) * w + 50]);
    EXPECT_FALSE(one->inside[0]);
    EXPECT_FALSE(causticRegion(Image(w, h), true).has_value()); // no caustic layer
}

// The floor part of the caustic region on a gem scene (reproduce's brilliant finding and
// EdgeSharpness measure over it): the gem's projected pixels, grown, are left out.
TEST(CausticRegion, FloorRegionLeavesOutTheProjectedGem) {
    SceneParseResult r =
        parseSceneFile(std::string(GPM_SOURCE_DIR) + "/scenes/dissertation/fig5_9_brilliant.yaml");
    ASSERT_TRUE(r.ok());
    const SceneDesc& s = *r.scene;
    const int w = 137, h = 98;
    Vec2f c = projectToPixel(s.camera, w, h, s.camera.to); // the view's centre
    EXPECT_NEAR(c.x, w / 2.0, 1e-3);
    EXPECT_NEAR(c.y, h / 2.0, 1e-3);
    Image im(w, h);
    im.aovs["caustic"] = std::vector<Vec3f>(size_t(w) * h, Vec3f(1.0f)); // caustic everywhere
    auto floor = floorCausticRegion(im, s, 3);
    ASSERT_TRUE(floor.has_value());
    Mask gem = gemMask(s, w, h, 3), tight = gemMask(s, w, h, 0);
    size_t gemPx = gem.count();
    EXPECT_GT(tight.count(), size_t(0.05 * w * h)); // the stone fills part of the view
    EXPECT_GT(gemPx, tight.count());                // growing adds pixels
    EXPECT_EQ(floor->count(), size_t(w) * h - gemPx);
    // The stone's centre (girdle at y = 0.4148 before the tilt) is in the gem mask, the image's
    // corner on the floor is not.
    Vec2f stone = projectToPixel(s.camera, w, h, {0.0f, 0.4148f, 0.0f});
    EXPECT_TRUE(gem.inside[size_t(stone.y) * w + size_t(stone.x)]);
    EXPECT_FALSE(floor->inside[size_t(stone.y) * w + size_t(stone.x)]);
    EXPECT_TRUE(floor->inside[size_t(h - 1) * w]);
}
