// Captioned contact sheet with OpenImageIO (resize, paste, render_text).
#include "experiments/contact_sheet.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace gpm {

std::string reportFontPath() {
    for (const char* p :
         {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
          "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
        if (std::filesystem::exists(p)) return p;
    return "";
}

namespace {
// Splits a caption into at most two lines of about `width` characters, at "; " or spaces.
std::vector<std::string> wrap(const std::string& s, size_t width) {
    if (s.size() <= width) return {s};
    size_t cut = s.rfind("; ", width);
    if (cut == std::string::npos || cut == 0) cut = s.rfind(' ', width);
    if (cut == std::string::npos || cut == 0) cut = width;
    std::string a = s.substr(0, cut), b = s.substr(cut);
    while (!b.empty() && (b[0] == ';' || b[0] == ' ')) b.erase(0, 1);
    if (b.size() > width) b = b.substr(0, width - 3) + "...";
    return {a, b};
}
} // namespace

void writeCaptionedContactSheet(const std::vector<std::string>& previews,
                                const std::vector<std::string>& captions,
                                const std::string& outPath, int tile) {
    using namespace OIIO;
    const int n = int(previews.size());
    if (n == 0) throw std::runtime_error("contact sheet: no items");
    const int pad = 8, captionH = 36;
    const int cols = int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    ImageSpec spec(cols * (tile + pad) + pad, rows * (tile + captionH + pad) + pad, 3,
                   TypeDesc::FLOAT);
    ImageBuf sheet(spec);
    const float bg[3] = {0.1f, 0.1f, 0.1f};
    ImageBufAlgo::fill(sheet, bg);
    const std::string font = reportFontPath();
    const float white[3] = {0.95f, 0.95f, 0.95f};
    for (int i = 0; i < n; ++i) {
        const int x0 = pad + (i % cols) * (tile + pad),
                  y0 = pad + (i / cols) * (tile + captionH + pad);
        std::error_code ec;
        ImageBuf src(previews[i]);
        if (std::filesystem::exists(previews[i], ec) && src.read(0, 0, true, TypeDesc::FLOAT) &&
            src.spec().width > 0 && src.spec().height > 0) {
            const ImageSpec& s = src.spec();
            const double scale = std::min(double(tile) / s.width, double(tile) / s.height);
            const int w = std::max(1, int(s.width * scale)), h = std::max(1, int(s.height * scale));
            ImageBuf rgb = s.nchannels >= 3 ? ImageBufAlgo::channels(src, 3, {0, 1, 2})
                                            : ImageBufAlgo::channels(src, 3, {0, 0, 0});
            ImageBuf fitted = ImageBufAlgo::resize(rgb, "", 0, ROI(0, w, 0, h, 0, 1, 0, 3));
            ImageBufAlgo::paste(sheet, x0 + (tile - w) / 2, y0 + (tile - h) / 2, 0, 0, fitted);
        }
        if (font.empty() || i >= int(captions.size())) continue;
        std::vector<std::string> lines = wrap(captions[i], size_t(std::max(8, tile / 6)));
        for (size_t l = 0; l < lines.size(); ++l)
            ImageBufAlgo::render_text(sheet, x0 + 2, y0 + tile + 14 + int(l) * 15, lines[l], 11,
                                      font, white);
    }
    std::string tmp = outPath + ".tmp.png";
    if (!sheet.write(tmp, TypeDesc::UINT8))
        throw std::runtime_error("cannot write " + outPath + ": " + sheet.geterror());
    std::error_code ec;
    std::filesystem::rename(tmp, outPath, ec);
    if (ec) throw std::runtime_error("cannot rename " + tmp + ": " + ec.message());
}

} // namespace gpm
