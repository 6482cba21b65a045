// The caustic region gpm study and gpm reproduce share.
#include "engine/analysis/caustic_region.h"

#include <gtest/gtest.h>

#include <cstdlib>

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
