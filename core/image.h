// A float RGB image with named extra layers (AOVs).
#pragma once

#include "core/math.h"

#include <map>
#include <string>
#include <vector>

namespace gpm {

struct Image {
    int width = 0, height = 0;
    std::vector<Vec3f> pixels;                       // row-major, top row first
    std::map<std::string, std::vector<Vec3f>> aovs;  // same size as pixels

    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(size_t(w) * h) {}
    Vec3f& at(int x, int y) { return pixels[size_t(y) * width + x]; }
    const Vec3f& at(int x, int y) const { return pixels[size_t(y) * width + x]; }
};

} // namespace gpm
