// Captioned contact sheet: previews resized and pasted, captions drawn (core/image_file.h).
#include "experiments/contact_sheet.h"

#include "core/image_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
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

// A preview scaled to fit a tile, as RGB (grey for fewer channels); none if it cannot be read.
std::optional<ImageFile> fittedPreview(const std::string& path, int tile) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return std::nullopt;
    ImageFile src;
    try {
        src = readImageFile(path);
    } catch (const ImagePluginError&) {
        throw;
    } catch (const std::exception&) {
        return std::nullopt; // an unreadable preview leaves its tile empty
    }
    if (src.width <= 0 || src.height <= 0 || src.channels <= 0) return std::nullopt;
    const double scale = std::min(double(tile) / src.width, double(tile) / src.height);
    const int w = std::max(1, int(src.width * scale)), h = std::max(1, int(src.height * scale));
    return resizeImage(rgbChannels(src), w, h);
}

// Copies an RGB image into the RGB sheet with its top left corner at (x0, y0), clipped.
void pasteInto(std::vector<float>& sheet, int sheetW, int sheetH, const ImageFile& img, int x0,
               int y0) {
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const int X = x0 + x, Y = y0 + y;
            if (X < 0 || Y < 0 || X >= sheetW || Y >= sheetH) continue;
            for (size_t c = 0; c < 3; ++c)
                sheet[(size_t(Y) * size_t(sheetW) + size_t(X)) * 3 + c] =
                    img.pixels[(size_t(y) * size_t(img.width) + size_t(x)) * 3 + c];
        }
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
    const int n = int(previews.size());
    if (n == 0) throw std::runtime_error("contact sheet: no items");
    const std::string font = reportFontPath();
    const int textWidth = tile - 4;
    auto measure = [&font](const std::string& s) { return gpm::textWidth(s, kFontSize, font); };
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
    const int sheetW = cols * (tile + pad) + pad, sheetH = rows * (tile + captionH + pad) + pad;
    std::vector<float> sheet(size_t(sheetW) * size_t(sheetH) * 3, 0.1f);
    std::vector<TextLabel> text;
    for (int i = 0; i < n; ++i) {
        const int x0 = pad + (i % cols) * (tile + pad),
                  y0 = pad + (i / cols) * (tile + captionH + pad);
        if (std::optional<ImageFile> fitted = fittedPreview(previews[size_t(i)], tile))
            pasteInto(sheet, sheetW, sheetH, *fitted, x0 + (tile - fitted->width) / 2,
                      y0 + (tile - fitted->height) / 2);
        const std::vector<std::string>& caption = lines[size_t(i)];
        for (size_t l = 0; l < caption.size(); ++l)
            text.push_back({x0 + 2,
                            y0 + tile + 14 + int(l) * kLineHeight,
                            caption[l],
                            kFontSize,
                            {0.95f, 0.95f, 0.95f}});
    }
    drawText({sheetW, sheetH, 3, PixelType::Float, sheet.data()}, text, font);
    std::string tmp = outPath + ".tmp.png";
    try {
        writeRgb8File(tmp, sheetW, sheetH, sheet.data());
    } catch (const ImagePluginError&) {
        throw;
    } catch (const std::exception& e) {
        throw std::runtime_error("cannot write " + outPath + ": " + e.what());
    }
    std::error_code ec;
    std::filesystem::rename(tmp, outPath, ec);
    if (ec) throw std::runtime_error("cannot rename " + tmp + ": " + ec.message());
}

} // namespace gpm
