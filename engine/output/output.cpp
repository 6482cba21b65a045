// EXR / PNG / stats writing through OpenImageIO, atomically (temp name + rename).
#include "engine/output/output.h"
#include "core/version.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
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

void writeImage(const std::string& format, const std::string& path, const OIIO::ImageSpec& spec,
                const float* data) {
    std::string tmp = tempName(path);
    auto out = OIIO::ImageOutput::create(format);
    if (!out) throw std::runtime_error("OpenImageIO cannot create a " + format + " writer");
    if (!out->open(tmp, spec))
        throw std::runtime_error("cannot open " + tmp + ": " + out->geterror());
    bool ok = out->write_image(OIIO::TypeDesc::FLOAT, data);
    ok = out->close() && ok;
    if (!ok) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw std::runtime_error("cannot write " + path + ": " + out->geterror());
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
    OIIO::ImageSpec spec(image.width, image.height, nch,
                         floatExr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF);
    spec.channelnames = {"R", "G", "B"};
    // Counts stay exact in float: half holds integers only to 2048 and overflows at 65504.
    const OIIO::TypeDesc base = floatExr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::HALF;
    std::vector<OIIO::TypeDesc> formats(3, base);
    bool mixed = false;
    for (auto& [name, layer] : image.aovs) {
        spec.channelnames.push_back(name + ".R");
        spec.channelnames.push_back(name + ".G");
        spec.channelnames.push_back(name + ".B");
        const bool count = name == "samples";
        mixed = mixed || (count && !floatExr);
        formats.insert(formats.end(), 3, count ? OIIO::TypeDesc::FLOAT : base);
    }
    if (mixed) spec.channelformats = formats;
    spec.attribute("compression", "zip");
    for (auto& [k, v] : metadata) spec.attribute("gpm:" + k, v);
    spec.attribute("Software", std::string("gpm ") + gpmVersion());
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
    writeImage("openexr", path, spec, data.data());
}

void writePng(const std::string& path, const Image& image, float exposure) {
    std::vector<uint8_t> rgb8 = toneMapPreview(image, exposure);
    std::vector<float> data(rgb8.size());
    for (size_t i = 0; i < rgb8.size(); ++i) data[i] = float(rgb8[i]) / 255.0f;
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    writeImage("png", path, spec, data.data());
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
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error("cannot open " + path + ": " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    Image img(spec.width, spec.height);
    std::vector<float> data(size_t(spec.width) * spec.height * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, data.data()))
        throw std::runtime_error("cannot read " + path + ": " + in->geterror());
    std::map<std::string, std::array<int, 3>> layers;
    std::array<int, 3> rgb{-1, -1, -1};
    for (int c = 0; c < spec.nchannels; ++c) {
        const std::string& n = spec.channelnames[size_t(c)];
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
    size_t n = size_t(spec.width) * spec.height;
    auto fill = [&](std::vector<Vec3f>& dst, const std::array<int, 3>& ch) {
        dst.assign(n, Vec3f(0, 0, 0));
        for (size_t i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k)
                if (ch[size_t(k)] >= 0)
                    dst[i][k] = data[i * size_t(spec.nchannels) + size_t(ch[size_t(k)])];
    };
    fill(img.pixels, rgb);
    for (auto& [name, ch] : layers) fill(img.aovs[name], ch);
    if (metadata)
        for (auto& a : spec.extra_attribs) {
            std::string name = a.name().string();
            if (name.rfind("gpm:", 0) == 0) (*metadata)[name.substr(4)] = a.get_string();
        }
    in->close();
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
