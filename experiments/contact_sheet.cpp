// Captioned contact sheet with OpenImageIO (resize, paste, render_text).
#include "experiments/contact_sheet.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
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

constexpr const char* kEllipsis = "\u2026";
constexpr int kFontSize = 11, kLineHeight = 15;

struct Piece {
    std::string text;
    bool spaceBefore = false;
};

// The caption in unbreakable pieces: a space ends one (and is dropped), a separator ends one and
// stays with it.
std::vector<Piece> pieces(const std::string& s) {
    std::vector<Piece> out;
    Piece cur;
    for (size_t i = 0; i < s.size(); ++i) {
        const char c = s[i];
        if (c == ' ') {
            if (!cur.text.empty()) out.push_back(cur);
            cur = {"", true};
            continue;
        }
        cur.text += c;
        const bool dotBeforeLetter =
            c == '.' && i + 1 < s.size() && std::isalpha(static_cast<unsigned char>(s[i + 1]));
        if (std::strchr("-_;,/=", c) || dotBeforeLetter) {
            out.push_back(cur);
            cur = {"", false};
        }
    }
    if (!cur.text.empty()) out.push_back(cur);
    return out;
}

// Drops characters (whole UTF-8 sequences) from the end until text + "…" fits.
std::string shorten(std::string s, int maxWidth, const std::function<int(const std::string&)>& w) {
    while (!s.empty() && w(s + kEllipsis) > maxWidth) {
        while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
        if (!s.empty()) s.pop_back(); // the last character's first byte
    }
    return s + kEllipsis;
}

} // namespace

std::vector<std::string> wrapCaption(const std::string& text, int maxWidth, size_t maxLines,
                                     const std::function<int(const std::string&)>& width) {
    std::vector<std::string> lines;
    std::string line;
    for (const Piece& p : pieces(text)) {
        std::string joined = line.empty() ? p.text : line + (p.spaceBefore ? " " : "") + p.text;
        if (width(joined) <= maxWidth) {
            line = joined;
            continue;
        }
        if (!line.empty()) lines.push_back(line);
        line = width(p.text) <= maxWidth ? p.text : shorten(p.text, maxWidth, width);
    }
    if (!line.empty()) lines.push_back(line);
    if (maxLines > 0 && lines.size() > maxLines) {
        lines.resize(maxLines);
        lines.back() = shorten(lines.back(), maxWidth, width);
    }
    return lines;
}

void writeCaptionedContactSheet(const std::vector<std::string>& previews,
                                const std::vector<std::string>& captions,
                                const std::string& outPath, int tile) {
    using namespace OIIO;
    const int n = int(previews.size());
    if (n == 0) throw std::runtime_error("contact sheet: no items");
    const std::string font = reportFontPath();
    const int textWidth = tile - 4;
    auto measure = [&font](const std::string& s) {
        return OIIO::ImageBufAlgo::text_size(s, kFontSize, font).width();
    };
    std::vector<std::vector<std::string>> lines(static_cast<size_t>(n));
    size_t strip = 2;
    for (int i = 0; i < n && !font.empty(); ++i)
        if (i < int(captions.size())) {
            lines[size_t(i)] = wrapCaption(captions[size_t(i)], textWidth, 4, measure);
            strip = std::max(strip, lines[size_t(i)].size());
        }
    const int pad = 8, captionH = 6 + kLineHeight * int(strip);
    const int cols = int(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    ImageSpec spec(cols * (tile + pad) + pad, rows * (tile + captionH + pad) + pad, 3,
                   TypeDesc::FLOAT);
    ImageBuf sheet(spec);
    const float bg[3] = {0.1f, 0.1f, 0.1f};
    ImageBufAlgo::fill(sheet, bg);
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
        const std::vector<std::string>& text = lines[size_t(i)];
        for (size_t l = 0; l < text.size(); ++l)
            ImageBufAlgo::render_text(sheet, x0 + 2, y0 + tile + 14 + int(l) * kLineHeight, text[l],
                                      kFontSize, font, white);
    }
    std::string tmp = outPath + ".tmp.png";
    if (!sheet.write(tmp, TypeDesc::UINT8))
        throw std::runtime_error("cannot write " + outPath + ": " + sheet.geterror());
    std::error_code ec;
    std::filesystem::rename(tmp, outPath, ec);
    if (ec) throw std::runtime_error("cannot rename " + tmp + ": " + ec.message());
}

} // namespace gpm
