// Image files (OpenEXR, PNG, Radiance HDR: whatever OpenImageIO reads and writes) behind a small
// API of our own. OpenImageIO and the ~260 shared libraries it needs live in a plugin,
// libgpm_oiio.so, loaded on the first call, so a command that touches no image file starts
// without them (docs/engine.md, "Start-up").
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gpm {

enum class PixelType { UInt8, Half, Float };

struct ImageFileInfo {
    int width = 0, height = 0, channels = 0;
};

// A whole image as interleaved float channels, rows top first.
struct ImageFile {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    std::vector<std::string> channelNames;
    std::map<std::string, std::string> attributes; // the file's metadata, as text
};

// What to write: the pixels as float or as 8-bit (set one), the channel names (empty: the
// format's default), the type stored for all channels (one entry) or for each, and attributes
// (e.g. "compression", "zip") in order.
struct ImageWrite {
    int width = 0, height = 0, channels = 0;
    const float* floats = nullptr;
    const uint8_t* bytes = nullptr;
    std::vector<std::string> channelNames;
    std::vector<PixelType> channelTypes{PixelType::UInt8};
    std::vector<std::pair<std::string, std::string>> attributes;
};

// Pixels to draw text into, in place (UInt8 or Float, interleaved, rows top first).
struct ImageView {
    int width = 0, height = 0, channels = 0;
    PixelType type = PixelType::UInt8;
    void* pixels = nullptr;
};

struct TextLabel {
    int x = 0, y = 0; // where the text's baseline starts
    std::string text;
    int size = 12; // pixels
    std::array<float, 3> colour{0, 0, 0};
};

// The plugin could not be loaded: the message names every path tried and dlerror()'s reason.
struct ImagePluginError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Every function below loads the plugin on first use and throws ImagePluginError if it cannot;
// file problems throw std::runtime_error unless said otherwise.

// The header only. False with OpenImageIO's reason (may be empty) if the file cannot be opened.
bool readImageInfo(const std::string& path, ImageFileInfo& info, std::string& error);
ImageFile readImageFile(const std::string& path);
// format: "openexr", "png", ...; empty: from the file name's extension.
void writeImageFile(const std::string& path, const ImageWrite& image,
                    const std::string& format = "");
// 8-bit RGB (e.g. a PNG) from bytes, or from floats in 0..1 (rounded).
void writeRgb8File(const std::string& path, int width, int height, const uint8_t* rgb,
                   const std::string& format = "");
void writeRgb8File(const std::string& path, int width, int height, const float* rgb,
                   const std::string& format = "");
// Text in a TrueType font file; nothing is drawn (and the width is 0) without a usable font.
int textWidth(const std::string& text, int size, const std::string& font);
void drawText(const ImageView& canvas, const std::vector<TextLabel>& labels,
              const std::string& font);
// Resampled to width × height with OpenImageIO's default filter for the change of size.
ImageFile resizeImage(const ImageFile& src, int width, int height);

// The first three channels, or the first as grey when there are fewer (no plugin needed).
ImageFile rgbChannels(const ImageFile& image);

// The plugin's path, loading it now: where to look is the environment variable
// GPM_IMAGE_PLUGIN (if set, the only place), then ../lib/ beside the executable, then the build
// tree's copy.
std::string imagePluginPath();

} // namespace gpm
