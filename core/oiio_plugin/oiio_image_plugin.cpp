// libgpm_oiio.so: core/image_file.h's functions on OpenImageIO. The only file that includes
// OpenImageIO outside the tests; core/image_file.cpp loads it with dlopen on first use.
#include "core/image_plugin.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

namespace {

using namespace gpm;

OIIO::TypeDesc oiioType(PixelType t) {
    switch (t) {
    case PixelType::UInt8:
        return OIIO::TypeDesc::UINT8;
    case PixelType::Half:
        return OIIO::TypeDesc::HALF;
    case PixelType::Float:
        return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::UNKNOWN;
}

bool oiioReadInfo(const std::string& path, ImageFileInfo& info, std::string& error) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        error = OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    info = {spec.width, spec.height, spec.nchannels};
    in->close();
    return true;
}

bool oiioRead(const std::string& path, ImageFile& image, std::string& error) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        error = "cannot open " + path + ": " + OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    image.width = spec.width, image.height = spec.height, image.channels = spec.nchannels;
    image.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
        error = "cannot read " + path + ": " + in->geterror();
        return false;
    }
    image.channelNames = spec.channelnames;
    for (const OIIO::ParamValue& a : spec.extra_attribs)
        image.attributes[a.name().string()] = a.get_string();
    in->close();
    return true;
}

bool oiioWrite(const std::string& path, const std::string& format, const ImageWrite& image,
               std::string& error) {
    OIIO::ImageSpec spec(image.width, image.height, image.channels,
                         oiioType(image.channelTypes.at(0)));
    if (!image.channelNames.empty()) spec.channelnames = image.channelNames;
    if (image.channelTypes.size() > 1)
        for (PixelType t : image.channelTypes) spec.channelformats.push_back(oiioType(t));
    for (const auto& [key, value] : image.attributes) spec.attribute(key, value);
    auto out = OIIO::ImageOutput::create(format.empty() ? path : format);
    if (!out) {
        error = "OpenImageIO cannot create a writer for " + path + ": " + OIIO::geterror();
        return false;
    }
    if (!out->open(path, spec)) {
        error = "cannot open " + path + ": " + out->geterror();
        return false;
    }
    bool ok = image.floats ? out->write_image(OIIO::TypeDesc::FLOAT, image.floats)
                           : out->write_image(OIIO::TypeDesc::UINT8, image.bytes);
    ok = out->close() && ok;
    if (!ok) error = "cannot write " + path + ": " + out->geterror();
    return ok;
}

int oiioTextWidth(const std::string& text, int size, const std::string& font) {
    const OIIO::ROI box = OIIO::ImageBufAlgo::text_size(text, size, font);
    (void)OIIO::geterror();
    return box.defined() ? box.width() : 0;
}

void oiioDrawText(const ImageView& canvas, const std::vector<TextLabel>& labels,
                  const std::string& font) {
    const OIIO::TypeDesc type = oiioType(canvas.type);
    OIIO::ImageSpec spec(canvas.width, canvas.height, canvas.channels, type);
    OIIO::ImageBuf wrapped(spec, canvas.pixels);
    OIIO::ImageBuf img;
    img.copy(wrapped);
    for (const TextLabel& l : labels)
        OIIO::ImageBufAlgo::render_text(img, l.x, l.y, l.text, l.size, font, l.colour);
    // A missing font is not an error for a figure: it keeps its lines, unlabelled.
    (void)img.geterror();
    (void)OIIO::geterror();
    img.get_pixels(OIIO::ROI::All(), type, canvas.pixels);
}

bool oiioResize(const ImageFile& src, int width, int height, ImageFile& dst, std::string& error) {
    OIIO::ImageSpec spec(src.width, src.height, src.channels, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf in(spec, const_cast<float*>(src.pixels.data()));
    OIIO::ImageBuf out = OIIO::ImageBufAlgo::resize(
        in, "", 0, OIIO::ROI(0, width, 0, height, 0, 1, 0, src.channels));
    if (out.has_error()) {
        error = "cannot resize an image: " + out.geterror();
        return false;
    }
    dst.width = width, dst.height = height, dst.channels = src.channels;
    dst.pixels.resize(size_t(width) * size_t(height) * size_t(src.channels));
    return out.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, dst.pixels.data());
}

const ImagePluginApi kApi{kImagePluginVersion, oiioReadInfo, oiioRead,  oiioWrite,
                          oiioTextWidth,       oiioDrawText, oiioResize};

} // namespace

extern "C" __attribute__((visibility("default"))) const gpm::ImagePluginApi* gpm_image_plugin() {
    return &kApi;
}
