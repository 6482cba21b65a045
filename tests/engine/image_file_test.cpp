// core/image_file.h through the OpenImageIO plugin: EXR (mixed half and float channels, names,
// attributes) and PNG round trips, the header read, text and resizing.
#include "core/image_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace gpm;
namespace fs = std::filesystem;

namespace {

fs::path imageFileTestDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("gpm_image_file_test_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

const char* kDejaVu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

} // namespace

TEST(ImageFile, PluginLoadsFromTheBuildTree) {
    const std::string path = imagePluginPath();
    EXPECT_EQ(fs::path(path).filename(), "libgpm_oiio.so");
    EXPECT_TRUE(fs::exists(path)) << path;
}

TEST(ImageFile, ExrRoundTripKeepsChannelsTypesAndAttributes) {
    const fs::path dir = imageFileTestDir("exr");
    const int w = 5, h = 3, nc = 4;
    std::vector<float> px(size_t(w) * h * nc);
    // Values half holds exactly in the half channels; a count past half's 2048 in the float one.
    for (size_t i = 0; i < px.size(); ++i)
        px[i] = i % nc == 3 ? 4097.0f + float(i) : 0.25f * float(i % 16);
    ImageWrite out;
    out.width = w, out.height = h, out.channels = nc;
    out.floats = px.data();
    out.channelNames = {"R", "G", "B", "samples.R"};
    out.channelTypes = {PixelType::Half, PixelType::Half, PixelType::Half, PixelType::Float};
    out.attributes = {{"compression", "zip"}, {"gpm:scene", "round trip"}};
    const std::string path = (dir / "a.exr").string();
    writeImageFile(path, out, "openexr");

    ImageFileInfo info;
    std::string error;
    ASSERT_TRUE(readImageInfo(path, info, error)) << error;
    EXPECT_EQ(info.width, w);
    EXPECT_EQ(info.height, h);
    EXPECT_EQ(info.channels, nc);

    const ImageFile in = readImageFile(path);
    ASSERT_EQ(in.width, w);
    ASSERT_EQ(in.height, h);
    ASSERT_EQ(in.channels, nc);
    EXPECT_EQ(in.channelNames, out.channelNames);
    EXPECT_EQ(in.pixels, px);
    ASSERT_TRUE(in.attributes.count("gpm:scene"));
    EXPECT_EQ(in.attributes.at("gpm:scene"), "round trip");
    EXPECT_EQ(in.attributes.at("compression"), "zip");
}

TEST(ImageFile, PngRoundTripIsExactInEightBits) {
    const fs::path dir = imageFileTestDir("png");
    const int w = 16, h = 16;
    std::vector<uint8_t> px(size_t(w) * h * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(i * 7 % 256);
    ImageWrite out;
    out.width = w, out.height = h, out.channels = 3;
    out.bytes = px.data();
    const std::string path = (dir / "a.png").string();
    writeImageFile(path, out); // the format from the extension

    const ImageFile in = readImageFile(path);
    ASSERT_EQ(in.width, w);
    ASSERT_EQ(in.height, h);
    ASSERT_EQ(in.channels, 3);
    for (size_t i = 0; i < px.size(); ++i)
        ASSERT_EQ(std::lround(in.pixels[i] * 255.0f), px[i]) << i;

    // Float pixels written as 8-bit land on the same bytes.
    std::vector<float> f(px.size());
    for (size_t i = 0; i < px.size(); ++i) f[i] = float(px[i]) / 255.0f;
    ImageWrite fromFloat = out;
    fromFloat.bytes = nullptr;
    fromFloat.floats = f.data();
    const std::string path2 = (dir / "b.png").string();
    writeImageFile(path2, fromFloat, "png");
    EXPECT_EQ(readImageFile(path2).pixels, in.pixels);
}

TEST(ImageFile, FileProblemsAreErrorsNotCrashes) {
    const fs::path dir = imageFileTestDir("bad");
    std::ofstream(dir / "not_an_image.exr") << "hello";
    ImageFileInfo info;
    std::string error;
    EXPECT_FALSE(readImageInfo((dir / "not_an_image.exr").string(), info, error));
    EXPECT_THROW(readImageFile((dir / "missing.png").string()), std::runtime_error);
    ImageWrite out;
    out.width = out.height = 1, out.channels = 3;
    const uint8_t px[3] = {1, 2, 3};
    out.bytes = px;
    EXPECT_THROW(writeImageFile((dir / "no" / "such" / "dir.png").string(), out),
                 std::runtime_error);
    out.floats = reinterpret_cast<const float*>(px); // both set: refused before the plugin
    EXPECT_THROW(writeImageFile((dir / "x.png").string(), out), std::invalid_argument);
}

TEST(ImageFile, ResizeAndRgbChannels) {
    ImageFile grey;
    grey.width = 8, grey.height = 4, grey.channels = 1;
    grey.pixels.assign(32, 0.5f);
    const ImageFile rgb = rgbChannels(grey);
    ASSERT_EQ(rgb.channels, 3);
    ASSERT_EQ(rgb.pixels.size(), 96u);
    EXPECT_EQ(rgb.pixels[5], 0.5f);
    const ImageFile small = resizeImage(rgb, 4, 2);
    EXPECT_EQ(small.width, 4);
    EXPECT_EQ(small.height, 2);
    ASSERT_EQ(small.pixels.size(), 24u);
    for (float v : small.pixels) EXPECT_NEAR(v, 0.5f, 1e-5f); // a flat image stays flat
}

TEST(ImageFile, TextDrawsWithAFontAndNothingWithout) {
    std::vector<uint8_t> px(size_t(80) * 24 * 3, 255);
    const std::vector<uint8_t> blank = px;
    drawText({80, 24, 3, PixelType::UInt8, px.data()}, {{2, 18, "gpm", 14}}, "/no/such/font.ttf");
    EXPECT_EQ(px, blank);
    EXPECT_EQ(textWidth("gpm", 14, "/no/such/font.ttf"), 0);
    if (!fs::exists(kDejaVu)) GTEST_SKIP() << "no DejaVu font";
    EXPECT_GT(textWidth("gpm", 14, kDejaVu), 10);
    drawText({80, 24, 3, PixelType::UInt8, px.data()}, {{2, 18, "gpm", 14}}, kDejaVu);
    EXPECT_NE(px, blank);
}
