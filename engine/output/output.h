// Render outputs: OpenEXR (through core/image_file.h) with AOV layers and metadata, a tone-mapped
// PNG preview, and the stats files. Every file is written to a temporary name and renamed into
// place.
#pragma once

#include "core/image.h"
#include "engine/render_control.h"
#include "scenedesc/scene_desc.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace gpm {

// Preview tone map: linear RGB × 2^exposure → ACES filmic fit (Narkowicz 2015) → sRGB OETF.
float acesFilm(float x);
float srgbOetf(float linear);
std::vector<uint8_t> toneMapPreview(const Image& image,
                                    float exposure = 0.0f); // RGB8, rows top first

// EXR channels R, G, B then "<aov>.R", "<aov>.G", "<aov>.B" per layer; half unless floatExr.
// Metadata keys are stored as "gpm:<key>" string attributes. Throws std::runtime_error.
void writeExr(const std::string& path, const Image& image, bool floatExr,
              const std::map<std::string, std::string>& metadata);
void writePng(const std::string& path, const Image& image, float exposure = 0.0f);
// Writes text to path atomically (temp file + rename).
void writeTextFile(const std::string& path, const std::string& text);

// Reads an EXR back (tests, tools): RGB into pixels, "<layer>.R/G/B" into aovs.
Image readExr(const std::string& path, std::map<std::string, std::string>* metadata = nullptr);

// Writes DIR/NAME.exr (half RGB, or float), DIR/NAME.png (tone-mapped preview),
// DIR/NAME.stats.json and DIR/NAME.stats.md; each written to a temporary name and renamed.
struct OutputOptions {
    bool floatExr = false;
};
void writeOutputs(const RenderResult& result, const SceneDesc& scene, const std::string& dir,
                  const std::string& name, const OutputOptions& options = {});

} // namespace gpm
