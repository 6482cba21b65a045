// The image plugin's loader (dlopen on first use) and the calls through its table.
#include "core/image_file.h"
#include "core/image_plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <type_traits>

namespace gpm {

namespace {

constexpr const char* kPluginName = "libgpm_oiio.so";

struct LoadedPlugin {
    const ImagePluginApi* api = nullptr;
    std::string path;
    std::string failure;
};

std::vector<std::string> pluginCandidates() {
    if (const char* env = std::getenv("GPM_IMAGE_PLUGIN"); env && *env) return {env};
    std::vector<std::string> out;
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    // An installed <prefix>/bin/gpm and a build tree's build/cli/gpm both find <...>/lib/.
    if (!ec) out.push_back((exe.parent_path().parent_path() / "lib" / kPluginName).string());
#ifdef GPM_IMAGE_PLUGIN_BUILD_PATH
    out.push_back(GPM_IMAGE_PLUGIN_BUILD_PATH);
#endif
    return out;
}

LoadedPlugin loadPlugin() {
    LoadedPlugin p;
    std::string tried;
    for (const std::string& path : pluginCandidates()) {
        void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        const char* why = handle ? nullptr : ::dlerror();
        if (handle) {
            auto entry =
                reinterpret_cast<const ImagePluginApi* (*)()>(::dlsym(handle, "gpm_image_plugin"));
            const ImagePluginApi* api = entry ? entry() : nullptr;
            if (api && api->version == kImagePluginVersion) {
                p.api = api;
                p.path = path;
                return p; // never closed: OpenImageIO keeps threads and caches to exit
            }
            why = !entry ? "no gpm_image_plugin symbol" : "another build's plugin (version)";
        }
        tried += "\n  " + path + ": " + (why ? why : "unknown error");
    }
    p.failure = "cannot load the image plugin " + std::string(kPluginName) +
                " (OpenImageIO), needed to read or write image files; tried:" + tried +
                "\nset GPM_IMAGE_PLUGIN to its path";
    return p;
}

const LoadedPlugin& loadedPlugin() {
    static std::once_flag once;
    static LoadedPlugin loaded;
    std::call_once(once, [] { loaded = loadPlugin(); });
    if (!loaded.api) throw ImagePluginError(loaded.failure);
    return loaded;
}

const ImagePluginApi& plugin() {
    return *loadedPlugin().api;
}

template <class T>
void writeRgb8Pixels(const std::string& path, int width, int height, const T* pixels,
                     const std::string& format) {
    ImageWrite image;
    image.width = width, image.height = height, image.channels = 3;
    if constexpr (std::is_same_v<T, float>)
        image.floats = pixels;
    else
        image.bytes = pixels;
    writeImageFile(path, image, format);
}

} // namespace

bool readImageInfo(const std::string& path, ImageFileInfo& info, std::string& error) {
    return plugin().readInfo(path, info, error);
}

ImageFile readImageFile(const std::string& path) {
    ImageFile image;
    std::string error;
    if (!plugin().read(path, image, error)) throw std::runtime_error(error);
    return image;
}

void writeImageFile(const std::string& path, const ImageWrite& image, const std::string& format) {
    if (!image.floats == !image.bytes)
        throw std::invalid_argument("writeImageFile: set one of floats and bytes");
    std::string error;
    if (!plugin().write(path, format, image, error)) throw std::runtime_error(error);
}

void writeRgb8File(const std::string& path, int width, int height, const uint8_t* rgb,
                   const std::string& format) {
    writeRgb8Pixels(path, width, height, rgb, format);
}

void writeRgb8File(const std::string& path, int width, int height, const float* rgb,
                   const std::string& format) {
    writeRgb8Pixels(path, width, height, rgb, format);
}

int textWidth(const std::string& text, int size, const std::string& font) {
    return plugin().textWidth(text, size, font);
}

void drawText(const ImageView& canvas, const std::vector<TextLabel>& labels,
              const std::string& font) {
    plugin().drawText(canvas, labels, font);
}

ImageFile resizeImage(const ImageFile& src, int width, int height) {
    ImageFile dst;
    std::string error;
    if (!plugin().resize(src, width, height, dst, error)) throw std::runtime_error(error);
    return dst;
}

ImageFile rgbChannels(const ImageFile& image) {
    ImageFile rgb;
    rgb.width = image.width, rgb.height = image.height, rgb.channels = 3;
    const size_t n = size_t(image.width) * size_t(image.height), nc = size_t(image.channels);
    rgb.pixels.resize(n * 3);
    for (size_t p = 0; p < n && nc > 0; ++p)
        for (size_t c = 0; c < 3; ++c)
            rgb.pixels[p * 3 + c] = image.pixels[p * nc + (nc >= 3 ? c : 0)];
    return rgb;
}

std::string imagePluginPath() {
    return loadedPlugin().path;
}

} // namespace gpm
