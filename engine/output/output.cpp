// EXR / PNG / stats writing (images through core/image_file.h), atomically (temp name + rename).
#include "engine/output/output.h"
#include "core/image_file.h"
#include "core/version.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <unistd.h>

namespace gpm {

namespace fs = std::filesystem;

namespace {

std::string tempName(const std::string& path) {
    return path + ".tmp" + std::to_string(::getpid());
}

void commit(const std::string& tmp, const std::string& path) {
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw std::runtime_error("cannot rename " + tmp + " to " + path);
    }
}

// Runs `write` on a temporary name and renames it into place; a failed write leaves no file.
void writeImageAtomically(const std::string& path,
                          const std::function<void(const std::string& tmp)>& write) {
    std::string tmp = tempName(path);
    try {
        write(tmp);
    } catch (const ImagePluginError&) {
        throw;
    } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw std::runtime_error("cannot write " + path + ": " + e.what());
    }
    commit(tmp, path);
}

} // namespace

float acesFilm(float x) {
    // Narkowicz 2015, "ACES Filmic Tone Mapping Curve" (a fit of the RRT+ODT, input pre-scaled
    // by 0.6 as in his note so that 1.0 stays near 0.8 rather than clipping early).
    x *= 0.6f;
    const float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
    return std::clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0f, 1.0f);
}

float srgbOetf(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

std::vector<uint8_t> toneMapPreview(const Image& image, float exposure) {
    std::vector<uint8_t> out(size_t(image.width) * image.height * 3);
    float scale = std::exp2(exposure);
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        const Vec3f& p = image.pixels[i];
        for (int c = 0; c < 3; ++c) {
            float v = std::isfinite(p[c]) ? std::max(0.0f, p[c]) * scale : 0.0f;
            out[3 * i + c] = uint8_t(std::lround(srgbOetf(acesFilm(v)) * 255.0f));
        }
    }
    return out;
}

void writeExr(const std::string& path, const Image& image, bool floatExr,
              const std::map<std::string, std::string>& metadata) {
    int nch = 3 + 3 * int(image.aovs.size());
    ImageWrite spec;
    spec.width = image.width, spec.height = image.height, spec.channels = nch;
    spec.channelNames = {"R", "G", "B"};
    // Counts stay exact in float: half holds integers only to 2048 and overflows at 65504.
    const PixelType base = floatExr ? PixelType::Float : PixelType::Half;
    std::vector<PixelType> formats(3, base);
    bool mixed = false;
    for (auto& [name, layer] : image.aovs) {
        spec.channelNames.push_back(name + ".R");
        spec.channelNames.push_back(name + ".G");
        spec.channelNames.push_back(name + ".B");
        const bool count = name == "samples";
        mixed = mixed || (count && !floatExr);
        formats.insert(formats.end(), 3, count ? PixelType::Float : base);
    }
    spec.channelTypes = mixed ? formats : std::vector<PixelType>{base};
    spec.attributes.emplace_back("compression", "zip");
    for (auto& [k, v] : metadata) spec.attributes.emplace_back("gpm:" + k, v);
    spec.attributes.emplace_back("Software", std::string("gpm ") + gpmVersion());
    std::vector<float> data(size_t(image.width) * image.height * size_t(nch));
    for (size_t i = 0; i < image.pixels.size(); ++i) {
        float* px = &data[i * size_t(nch)];
        px[0] = image.pixels[i].x;
        px[1] = image.pixels[i].y;
        px[2] = image.pixels[i].z;
        int c = 3;
        for (auto& [name, layer] : image.aovs) {
            const Vec3f v = i < layer.size() ? layer[i] : Vec3f(0, 0, 0);
            px[c++] = v.x;
            px[c++] = v.y;
            px[c++] = v.z;
        }
    }
    spec.floats = data.data();
    writeImageAtomically(path,
                         [&](const std::string& tmp) { writeImageFile(tmp, spec, "openexr"); });
}

void writePng(const std::string& path, const Image& image, float exposure) {
    std::vector<uint8_t> rgb8 = toneMapPreview(image, exposure);
    std::vector<float> data(rgb8.size());
    for (size_t i = 0; i < rgb8.size(); ++i) data[i] = float(rgb8[i]) / 255.0f;
    writeImageAtomically(path, [&](const std::string& tmp) {
        writeRgb8File(tmp, image.width, image.height, data.data(), "png");
    });
}

void writeTextFile(const std::string& path, const std::string& text) {
    std::string tmp = tempName(path);
    {
        std::ofstream f(tmp, std::ios::binary);
        if (!f) throw std::runtime_error("cannot write " + tmp);
        f << text;
        if (!f) throw std::runtime_error("cannot write " + tmp);
    }
    commit(tmp, path);
}

Image readExr(const std::string& path, std::map<std::string, std::string>* metadata) {
    const ImageFile file = readImageFile(path);
    Image img(file.width, file.height);
    const std::vector<float>& data = file.pixels;
    std::map<std::string, std::array<int, 3>> layers;
    std::array<int, 3> rgb{-1, -1, -1};
    for (int c = 0; c < file.channels; ++c) {
        const std::string& n = file.channelNames[size_t(c)];
        auto dot = n.rfind('.');
        std::string layer = dot == std::string::npos ? "" : n.substr(0, dot);
        std::string ch = dot == std::string::npos ? n : n.substr(dot + 1);
        int idx = ch == "R" ? 0 : ch == "G" ? 1 : ch == "B" ? 2 : -1;
        if (idx < 0) continue;
        if (layer.empty())
            rgb[size_t(idx)] = c;
        else {
            auto [it, fresh] = layers.try_emplace(layer, std::array<int, 3>{-1, -1, -1});
            it->second[size_t(idx)] = c;
        }
    }
    size_t n = size_t(file.width) * size_t(file.height);
    auto fill = [&](std::vector<Vec3f>& dst, const std::array<int, 3>& ch) {
        dst.assign(n, Vec3f(0, 0, 0));
        for (size_t i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k)
                if (ch[size_t(k)] >= 0)
                    dst[i][k] = data[i * size_t(file.channels) + size_t(ch[size_t(k)])];
    };
    fill(img.pixels, rgb);
    for (auto& [name, ch] : layers) fill(img.aovs[name], ch);
    if (metadata)
        for (auto& [name, value] : file.attributes)
            if (name.rfind("gpm:", 0) == 0) (*metadata)[name.substr(4)] = value;
    return img;
}

void writeOutputs(const RenderResult& result, const SceneDesc& scene, const std::string& dir,
                  const std::string& name, const OutputOptions& options) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw std::runtime_error("cannot create output folder " + dir);
    const RenderStats& st = result.stats;
    std::map<std::string, std::string> meta;
    meta["scene"] = scene.name;
    meta["source"] = scene.sourceFile;
    meta["integrator"] = toString(scene.render.integrator);
    meta["spp"] = std::to_string(scene.render.spp);
    meta["seed"] = std::to_string(scene.render.seed);
    meta["version"] = gpmVersion();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3f", st.number("phases", "render_s"));
    meta["render_s"] = buf;
    std::snprintf(buf, sizeof buf, "%.3f", st.number("phases", "total_s"));
    meta["total_s"] = buf;
    for (auto& e : st.effects())
        if (e.name == "spectral") meta["spectral"] = e.simulated ? "on" : "off";
    fs::path base = fs::path(dir) / name;
    writeExr(base.string() + ".exr", result.image, options.floatExr, meta);
    writePng(base.string() + ".png", result.image);
    nlohmann::json j = st.toJson();
    j["scene"] = scene.name;
    j["version"] = gpmVersion();
    writeTextFile(base.string() + ".stats.json", j.dump(2) + "\n");
    writeTextFile(base.string() + ".stats.md", "# " + scene.name + " (" +
                                                   toString(scene.render.integrator) + ")\n\n" +
                                                   st.toMarkdown());
}

} // namespace gpm
