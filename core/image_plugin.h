// The table of functions the image plugin (libgpm_oiio.so, core/oiio_plugin/) hands to
// core/image_file.cpp. Internal to those two files: everything else uses core/image_file.h.
// Both sides are built together, so the table passes C++ types; the version guards against a
// plugin from another build.
#pragma once

#include "core/image_file.h"

#include <string>
#include <vector>

namespace gpm {

inline constexpr int kImagePluginVersion = 1;

// Every function returns false and sets `error` when it fails.
struct ImagePluginApi {
    int version;
    bool (*readInfo)(const std::string& path, ImageFileInfo& info, std::string& error);
    bool (*read)(const std::string& path, ImageFile& image, std::string& error);
    bool (*write)(const std::string& path, const std::string& format, const ImageWrite& image,
                  std::string& error);
    int (*textWidth)(const std::string& text, int size, const std::string& font);
    void (*drawText)(const ImageView& canvas, const std::vector<TextLabel>& labels,
                     const std::string& font);
    bool (*resize)(const ImageFile& src, int width, int height, ImageFile& dst, std::string& error);
};

} // namespace gpm

// The plugin's one exported symbol.
extern "C" const gpm::ImagePluginApi* gpm_image_plugin();
