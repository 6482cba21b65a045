// The adaptive render's sample-count heat map (experiments/sample_map.h).
#include "experiments/sample_map.h"
#include "tests/temp_dir.h"

#include <OpenImageIO/imagebuf.h>
#include <gtest/gtest.h>

namespace gpm {
namespace {

// Brightness rises along the scale, so the map reads in grey as well.
TEST(SampleMap, ColoursGetBrighterAlongTheScale) {
    double last = -1;
    for (int i = 0; i <= 20; ++i) {
        unsigned char c[3];
        sampleMapColour(i / 20.0, c);
        const double luma = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        EXPECT_GT(luma, last) << i;
        last = luma;
    }
}

TEST(SampleMap, WrittenOnlyWithASamplesLayerAndTheMostSampledPixelIsBrightest) {
    test::TempDir dir("sample_map");
    Image img(40, 30);
    EXPECT_FALSE(writeSampleMap(img, dir.path.string(), "plain"));
    EXPECT_FALSE(std::filesystem::exists(dir.path / "plain.samples.png"));
    std::vector<Vec3f> counts(40 * 30, Vec3f(4.0f));
    counts[5 * 40 + 7] = Vec3f(4000.0f);
    img.aovs["samples"] = counts;
    ASSERT_TRUE(writeSampleMap(img, dir.path.string(), "ada"));
    OIIO::ImageBuf buf((dir.path / "ada.samples.png").string());
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeDesc::UINT8));
    EXPECT_EQ(buf.spec().width, 40 + 70); // the image and the scale's bar
    EXPECT_GE(buf.spec().height, 30);
    unsigned char lo[3], hi[3];
    sampleMapColour(0, lo);
    sampleMapColour(1, hi);
    float p[3];
    buf.getpixel(7, 5, p, 3);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c] * 255, hi[c], 1.0);
    buf.getpixel(20, 20, p, 3);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c] * 255, lo[c], 1.0);
}

} // namespace
} // namespace gpm
